# The purpose task's default data (train.yaml picks data=${task}).
defaults:
  - umd_i
  - _self_
