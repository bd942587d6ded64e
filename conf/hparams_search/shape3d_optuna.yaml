# @package _global_
# Optuna (TPE) search for the eigenshape SVM on unseen objects:
#   python train.py hparams_search=shape3d_optuna [data.capture.sweep_deg=180 data.capture.n_views=7]
defaults:
  - override /task: shape3d
  - override /data: ycb_rendered
  - override /model: eigenshape_svm
  - override /hydra/sweeper: optuna
  - override /hydra/sweeper/sampler: tpe

optimized_metric: eval/acc_unseen_mean
export: false

hydra:
  mode: MULTIRUN
  sweeper:
    study_name: eigenshape_svm
    storage: null
    direction: maximize
    n_trials: 30
    n_jobs: 1
    sampler:
      seed: ${seed}
      n_startup_trials: 10
    params:
      model.estimator.n_components: int(interval(5, 40))
      model.estimator.C: tag(log, interval(0.1, 100.0))
      model.estimator.projection.size: choice(16, 24, 32, 48)
      data.keep_scale: choice(false, true)
