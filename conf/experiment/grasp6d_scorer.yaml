# @package _global_
# The learned grasp scorer over sampled candidates (python train.py experiment=grasp6d_scorer), on every
# 6-DoF label folder; validated on held-out scenes; then its success rates in the physics benchmark:
#   python simulate.py -m experiment=sim_vgn planner=logs/grasp6d_scorer/export
defaults:
  - override /task: grasp6d
  - override /data: grasp_candidates
  - override /model: grasp_scorer

hydra:
  run:
    dir: ${paths.log_dir}/grasp6d_scorer
