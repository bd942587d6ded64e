name: text_nb
task: text
description: "the paper's Multinomial Naive Bayes on preprocessed word counts"  # one line for train.py --help
paper: {cv/acc_lenient_mean: 0.69}
estimator:
  _target_: models.text_classical.NaiveBayesText
  _convert_: all
  preprocessing: ${data.preprocessing}
  alpha: 1.0
