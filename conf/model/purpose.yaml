# The purpose task's default model (train.yaml picks model=${task}).
defaults:
  - grasp_glm
  - _self_
