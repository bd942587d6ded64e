# @package _global_
# Optuna (TPE) search for the text task's best model, the tf-idf + GloVe SVM:
#   python train.py hparams_search=text_optuna [hydra.sweeper.n_trials=50]
# train.py returns optimized_metric; Optuna's best trial is in optimization_results.yaml and every
# trial in summary.md (with a plot of the metric against each parameter).
defaults:
  - override /task: text
  - override /data: text_grasps
  - override /model: text_svm_glove
  - override /hydra/sweeper: optuna
  - override /hydra/sweeper/sampler: tpe

optimized_metric: cv/acc_lenient_mean
export: false
task:
  protocol:
    n_repeats: 3

hydra:
  mode: MULTIRUN
  sweeper:
    study_name: text_svm_glove
    storage: null
    direction: maximize
    n_trials: 30
    n_jobs: 1
    sampler:
      seed: ${seed}
      n_startup_trials: 10
    params:
      model.estimator.C: tag(log, interval(0.05, 20.0))
      model.estimator.embedding_weight: interval(0.0, 3.0)
      model.estimator.min_df: choice(1, 2, 3)
      data.preprocessing.stem: choice(true, false)
