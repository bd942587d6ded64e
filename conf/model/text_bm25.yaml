name: text_bm25
task: text
description: "the paper's BM25+ scoring, one document per grasp from the training folds"  # one line for train.py --help
paper: {cv/acc_lenient_mean: 0.70}
estimator:
  _target_: models.text_classical.BM25PlusText
  _convert_: all
  preprocessing: ${data.preprocessing}
  k1: 1.5
  b: 0.75
  delta: 1.0
