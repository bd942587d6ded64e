# The shape3d task's default data (train.yaml picks data=${task}).
defaults:
  - ycb_rendered
  - _self_
