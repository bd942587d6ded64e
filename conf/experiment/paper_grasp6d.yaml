# @package _global_
# The volumetric grasp net on physics labels (python train.py experiment=paper_grasp6d), then its
# success rates in the physics benchmark: python simulate.py -m experiment=sim_vgn planner=logs/paper_grasp6d/export
# VGN's layer list with 3^3 decoder and head kernels: a plan in about 30 ms on 2 threads, where VGN's
# 5^3 ones take about 76 ms (docs/experiments/grasp6d.md); model=vgn alone is VGN's kernels.
defaults:
  - override /task: grasp6d

data:
  batch_size: 4  # scenes per step (about 190 executed grasps): 4x the steps of 16 for the same compute
model:
  max_epochs: 6  # on all 4,196 labelled scenes: 5,663 steps of 4 scenes, about 8 min an epoch on 2 threads alone
  module:
    decoder_kernels: [3, 3, 3]
    head_kernel: 3

hydra:
  run:
    dir: ${paths.log_dir}/paper_grasp6d
