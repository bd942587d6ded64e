# @package _global_
# Ablation grid for 3D grasp typing with PointNet (the model that reads points directly): the
# capture's sweep angle and number of views, the points per cloud, and scale normalisation
# (point_scale null: every cloud in the unit sphere, as the paper's size-normalised images;
# 0.1: metric size kept). Each capture setting renders and registers once (cached).
#   python train.py -m experiment=ablate_shape3d            (the eigenshape models: keep_scale)
defaults:
  - override /task: shape3d
  - override /data: ycb_rendered
  - override /model: pointnet
  - override /hydra/launcher: local_parallel

export: false

hydra:
  sweeper:
    params:
      data.capture.sweep_deg: 90,180
      data.capture.n_views: 4,7
      data.n_points: 256,512,1024
      data.point_scale: null,0.1
