# Early stopping on a validation split: use with data.val_fraction > 0. Applies to every fold.
defaults:
  - default
early_stopping:
  _target_: lightning.pytorch.callbacks.EarlyStopping
  monitor: val/loss
  patience: 5
  mode: min
