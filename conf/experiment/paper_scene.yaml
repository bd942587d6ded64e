# @package _global_
# The paper's classifier experiment on both real datasets, both classifiers:
#   python train.py -m experiment=paper_scene
defaults:
  - override /task: scene

hydra:
  sweeper:
    params:
      data: caltech_objects,trashnet
      model: bovw_svm,crop_cnn

# 5 random splits (the task's default): with 72 test images per Caltech split one split's
# accuracy has a standard error of ~0.04, so 3 splits could not tell two classifiers 0.03 apart.
task:
  protocol:
    n_repeats: 5
