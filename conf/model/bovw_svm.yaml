name: bovw_svm
task: scene
description: "the paper's bag of visual words (dense SIFT, k-means, linear SVM)"  # one line for train.py --help
paper: {eval/acc_mean: 0.87}
smoke: [model.estimator.vocabulary_size=64, model.estimator.max_side=96]  # the contract test's smallest fit
contract_test: slow  # its contract fit (10+ s) runs in make test, not in make test-fast
# Bag of visual words: dense SIFT, k-means vocabulary, L2-normalised histograms, linear SVM.
estimator:
  _target_: models.scene_bovw.BoVWClassifier
  _convert_: all
  vocabulary_size: 500  # MATLAB bagOfFeatures' default
  descriptor: sift  # or orb
  detector: dense  # or keypoints
  step: 8
  patch_size: 16
  max_side: 256
  C: 1.0
  max_vocab_descriptors: 100000
  seed: ${seed}
