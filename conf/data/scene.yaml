# The scene task's default data (train.yaml picks data=${task}).
defaults:
  - caltech_objects
  - _self_
