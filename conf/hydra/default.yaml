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
# python train.py --help: the tasks, their models and data, and the experiments (graspkit.registry)
help:
  app_name: graspkit
  header: ""
  footer: ""
  template: |-
    ${graspkit_help:}

    Hydra's own options: python train.py --hydra-help
