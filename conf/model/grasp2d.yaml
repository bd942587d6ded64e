# The grasp2d task's default model (train.yaml picks model=${task}).
defaults:
  - grasp_unet
  - _self_
