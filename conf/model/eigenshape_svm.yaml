name: eigenshape_svm
task: shape3d
description: "the paper's eigenshapes + SVM"  # one line for train.py --help
paper: {eval/acc_seen_mean: 0.875}
# PCA on projected depth images (eigenshapes), classified by svm.
estimator:
  _target_: models.eigenshape.EigenshapeClassifier
  _convert_: all
  projection:
    size: 32
    keep_scale: ${data.keep_scale}
  n_components: 20
  classifier: svm
  weights: inverse_eigenvalue  # euclid only
  hidden: [64]  # mlp only
  C: 10.0  # svm only
  seed: ${seed}
