name: text_nb
task: text
paper: {cv/acc_lenient_mean: 0.69}
estimator:
  _target_: models.text_classical.NaiveBayesText
  _convert_: all
  preprocessing: ${data.preprocessing}
  alpha: 1.0
