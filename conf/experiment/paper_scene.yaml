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

task:
  protocol:
    n_repeats: 3
