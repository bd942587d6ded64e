# @package _global_
# Ablation grid for the scene classifier (BoVW, the paper's): vocabulary size, descriptor
# (SIFT or ORB), and the segmentation variant in front of it (whole image, or the crop the
# paper's edge segmentation finds); Caltech objects, 2 balanced 70/30 splits, 2 jobs at a time.
#   python train.py -m experiment=ablate_scene [data=trashnet]
defaults:
  - override /task: scene
  - override /data: caltech_objects
  - override /model: bovw_svm
  - override /hydra/launcher: local_parallel

export: false
task:
  protocol:
    n_repeats: 2

hydra:
  sweeper:
    params:
      model.estimator.vocabulary_size: 100,250,500,1000
      model.estimator.descriptor: sift,orb
      data.segment: none,edge
