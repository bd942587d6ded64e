name: eigenshape_euclid
task: shape3d
description: "the paper's eigenshapes + weighted Euclidean nearest class (default)"  # one line for train.py --help
paper: {eval/acc_seen_mean: 0.891}
# PCA on projected depth images (eigenshapes), classified by euclid.
estimator:
  _target_: models.eigenshape.EigenshapeClassifier
  _convert_: all
  projection:
    size: 32
    keep_scale: ${data.keep_scale}
  n_components: 20
  classifier: euclid
  weights: inverse_eigenvalue  # euclid only
  hidden: [64]  # mlp only
  C: 10.0  # svm only
  seed: ${seed}
