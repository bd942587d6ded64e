# @package _global_
# The tool part model on the 14 workshop tools (python train.py experiment=tool_parts): 7 folds by tool,
# each fold's net exported beside the final one; then its grasps in physics, each tool planned by the
# net that never saw it: python simulate.py -m experiment=sim_tools planner=logs/tool_parts/export
defaults:
  - override /task: tool_parts

hydra:
  run:
    dir: ${paths.log_dir}/tool_parts
