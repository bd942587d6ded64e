# @package _global_
# Task-oriented grasping of the 14 real workshop tools in physics (python simulate.py -m experiment=sim_tools):
# every planner, each tool in `poses` seeded stable poses, each pose once per task (use, handover). The learned
# rows need their exports first: python train.py experiment=tool_parts; python train.py experiment=tool_purpose
defaults:
  - override /protocol: tools
  - override /hydra/launcher: local_parallel

hydra:
  sweeper:
    params:
      planner: tool_oracle,tool_geometric,task_agnostic,tool_parts,tool_purpose
  sweep:
    dir: ${paths.log_dir}/sim_tools
    subdir: ${hydra.job.num}_${planner}_${seed}

scene: tool
poses: 5  # per tool and task
seed: 0
