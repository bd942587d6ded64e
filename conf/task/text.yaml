# Text -> grasp type (Leveraging Publicly Available Textual Object Descriptions..., IROS 2022).
name: text
runner:
  _target_: graspkit.tasks.text.runner.TextTask
protocol:
  _target_: evaluation.protocols.RepeatedStratifiedKFold
  n_splits: 10
  n_repeats: 10
  seed: ${seed}
optimized_metric: cv/acc_lenient_mean
