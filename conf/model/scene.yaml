# The scene task's default model (train.yaml picks model=${task}).
defaults:
  - bovw_svm
  - _self_
