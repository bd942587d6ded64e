# @package _global_
# Seed 000's purpose maps for the tool protocol (python train.py experiment=tool_purpose): the U-Net purpose
# model on every UMD-i image, one protocol round as a check (the paper's figures: experiment=paper_purpose);
# then its grasps on the workshop tools: python simulate.py -m experiment=sim_tools planner=tool_purpose
defaults:
  - override /task: purpose
  - override /model: heatmap_cnn

task:
  protocol:
    n_rounds: 1
  runner:
    overlays: false

hydra:
  run:
    dir: ${paths.log_dir}/tool_purpose
