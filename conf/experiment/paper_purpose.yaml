# @package _global_
# The purpose paper's experiments (Tables II and III) for the baselines and the CNN:
#   python train.py -m experiment=paper_purpose
defaults:
  - override /task: purpose

hydra:
  sweeper:
    params:
      model: purpose_svm,grasp_glm,heatmap_cnn,heatmap_cnn_scratch
