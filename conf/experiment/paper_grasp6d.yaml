# @package _global_
# The volumetric grasp net on physics labels (python train.py experiment=paper_grasp6d), then its
# success rates in the physics benchmark: python simulate.py -m experiment=sim_vgn planner=logs/paper_grasp6d/export
defaults:
  - override /task: grasp6d

hydra:
  run:
    dir: ${paths.log_dir}/paper_grasp6d
