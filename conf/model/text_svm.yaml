name: text_svm
task: text
description: "the paper's tf-idf (min_df=2) + linear SVM (the task's default)"  # one line for train.py --help
paper: {cv/acc_lenient_mean: 0.79}
estimator:
  _target_: models.text_classical.TfidfSVMText
  _convert_: all
  preprocessing: ${data.preprocessing}
  min_df: 2  # the paper's cut-off: words seen in fewer than two objects are ignored
  C: 1.0
