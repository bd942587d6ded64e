# The grasp6d task's default data (train.yaml picks data=${task}).
defaults:
  - labels6d
  - _self_
