# Used by the final fit (the one that is exported); CV folds run without checkpoints or bars.
model_checkpoint:
  _target_: lightning.pytorch.callbacks.ModelCheckpoint
  dirpath: ${paths.output_dir}/checkpoints
  filename: "epoch_{epoch:03d}"
  save_last: true
  save_top_k: 1
  monitor: null
  auto_insert_metric_name: false
rich_progress_bar:
  _target_: lightning.pytorch.callbacks.RichProgressBar
