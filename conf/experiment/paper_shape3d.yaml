# @package _global_
# The cognitive-grasp experiment: every classifier, 90 and 180 degree sweeps.
#   python train.py -m experiment=paper_shape3d
defaults:
  - override /task: shape3d

hydra:
  sweeper:
    params:
      data.capture.sweep_deg: 90,180
      model: eigenshape_euclid,eigenshape_mlp,eigenshape_svm,pointnet

# 30 degrees between views in both sweeps
data:
  capture:
    n_views: ${eval_views:${data.capture.sweep_deg}}
