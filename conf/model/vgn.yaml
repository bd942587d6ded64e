name: vgn
task: grasp6d
description: "VGN (Breyer et al. 2020), written from the paper: a 3D FCN on the 40^3 TSDF, quality / orientation / opening per voxel"
paper: {}  # VGN publishes success rates (the physics table), not validation figures
max_epochs: 20
module:
  _target_: models.vgn_net.VGNModule
  _convert_: all
  _partial_: true
  encoder: [16, 32, 64]  # VGN's filters and kernels (5, 3, 3), stride 2
  decoder: [64, 32, 16]  # trilinear upsampling to 40^3 ...
  decoder_kernels: [3, 3, 5]  # ... with VGN's kernels
  head_kernel: 5  # the three heads' kernel (VGN's 5)
  lr: 0.001  # peak of the one-cycle schedule (AdamW)
  weight_decay: 0.0
  width_weight: 0.01  # VGN's weight of the opening loss
  positive_weight: 1.0  # the quality loss's weight on successes (1: VGN's plain cross-entropy)
