# @package _global_
# Optuna (TPE) search for the purpose task's GLM grasp maps (lower mean of FP and FN is better):
#   python train.py hparams_search=purpose_optuna
defaults:
  - override /task: purpose
  - override /data: umd_i
  - override /model: grasp_glm
  - override /hydra/sweeper: optuna
  - override /hydra/sweeper/sampler: tpe

optimized_metric: eval/grasp_fpfn_mean
export: false
task:
  runner:
    overlays: false

hydra:
  mode: MULTIRUN
  sweeper:
    study_name: grasp_glm
    storage: null
    direction: minimize
    n_trials: 25
    n_jobs: 1
    sampler:
      seed: ${seed}
      n_startup_trials: 8
    params:
      model.estimator.C: tag(log, interval(0.01, 10.0))
      model.estimator.other_weight: interval(0.0, 1.0)
      task.runner.threshold: interval(0.2, 0.8)
