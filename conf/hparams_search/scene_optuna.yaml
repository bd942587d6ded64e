# @package _global_
# Optuna (TPE) search for the scene task's BoVW classifier:
#   python train.py hparams_search=scene_optuna [data=trashnet]
defaults:
  - override /task: scene
  - override /data: caltech_objects
  - override /model: bovw_svm
  - override /hydra/sweeper: optuna
  - override /hydra/sweeper/sampler: tpe

optimized_metric: eval/acc_mean
export: false
task:
  protocol:
    n_repeats: 2

hydra:
  mode: MULTIRUN
  sweeper:
    study_name: bovw_svm
    storage: null
    direction: maximize
    n_trials: 20
    n_jobs: 1
    sampler:
      seed: ${seed}
      n_startup_trials: 6
    params:
      model.estimator.vocabulary_size: int(interval(100, 1500))
      model.estimator.step: choice(4, 6, 8, 12)
      model.estimator.patch_size: choice(12, 16, 24)
      model.estimator.C: tag(log, interval(0.01, 10.0))
