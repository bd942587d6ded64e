# @package _global_
# The paper's classifier experiment on both real datasets, both classifiers:
#   python train.py -m experiment=paper_scene
defaults:
  - override /task: scene

hydra:
  sweeper:
    params:
      data: caltech_objects,trashnet
      model: bovw_svm,crop_cnn,crop_cnn_scratch

# 5 random splits (the task's default): one Caltech split's accuracy (72 test images) has a
# standard error of about 0.04.
task:
  protocol:
    n_repeats: 5
