# The grasp6d task's default model (train.yaml picks model=${task}).
defaults:
  - vgn
  - _self_
