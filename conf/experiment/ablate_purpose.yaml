# @package _global_
# Ablation grid for purpose-based grasp maps: grid size (4:3, 64 x 48 in the paper), the
# feature scales of the 51-d Saxena features, and how images of other categories weigh in a
# purpose's GLM (category weighting); 4 rounds of category halves, 2 jobs at a time.
#   python train.py -m experiment=ablate_purpose
defaults:
  - override /task: purpose
  - override /data: umd_i
  - override /model: grasp_glm
  - override /hydra/launcher: local_parallel

export: false
task:
  runner:
    overlays: false

hydra:
  sweeper:
    params:
      task.runner.grid_cols: 32,64,96
      model.estimator.features.scales: "[1],[1,2],[1,2,4]"
      model.estimator.other_weight: 0.0,0.25,1.0
