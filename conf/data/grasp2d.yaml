# The grasp2d task's default data (train.yaml picks data=${task}).
defaults:
  - cornell
  - _self_
