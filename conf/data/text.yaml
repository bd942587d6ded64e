# The text task's default data (train.yaml picks data=${task}).
defaults:
  - text_grasps
  - _self_
