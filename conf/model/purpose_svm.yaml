name: purpose_svm
task: purpose
description: "the paper's shape context (60-d) + one-vs-all RBF SVMs for purpose detection"  # one line for train.py --help
optimized_metric: eval/purpose_error_mean
paper: {eval/purpose_error_mean: 13.83}
# Shape context (5 log-r x 12 theta = 60-d) -> one-vs-all SVMs, one per purpose.
estimator:
  _target_: models.purpose_classical.PurposeSVM
  _convert_: all
  shape_context:
    n_points: 1000
    r_bins: 5
    theta_bins: 12
    r_inner: 0.125
    r_outer: 2.0
    canny_low: null  # null = automatic (MATLAB-style)
    canny_high: null
    not_edge_fraction: 0.95
    work_side: 256
    seed: ${seed}
  C: 1.0
  kernel: rbf
  gamma: scale
  class_weight: balanced
  standardize: true  # per-bin standardisation before the RBF kernel
