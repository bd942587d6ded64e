# The text task's default model (train.yaml picks model=${task}).
defaults:
  - text_svm
  - _self_
