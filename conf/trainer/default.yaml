_target_: lightning.Trainer
default_root_dir: ${paths.output_dir}
accelerator: cpu
devices: 1
max_epochs: ${oc.select:model.max_epochs,30}  # a model config may set its own
min_epochs: 1
deterministic: true
log_every_n_steps: 1
enable_model_summary: false
