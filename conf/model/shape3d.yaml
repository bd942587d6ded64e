# The shape3d task's default model (train.yaml picks model=${task}).
defaults:
  - eigenshape_euclid
  - _self_
