run:
  dir: ${paths.log_dir}/${task.name}/runs/${now:%Y-%m-%d_%H-%M-%S}_${model.name}
sweep:
  dir: ${paths.log_dir}/${task.name}/multiruns/${now:%Y-%m-%d_%H-%M-%S}
  subdir: ${hydra.job.num}_${model.name}
job:
  chdir: false
callbacks:
  summary:
    _target_: graspkit.hydra_callbacks.MultirunSummary
