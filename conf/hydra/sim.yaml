run:
  dir: ${paths.log_dir}/sim/runs/${now:%Y-%m-%d_%H-%M-%S}_${scene}
sweep:
  dir: ${paths.log_dir}/sim/multiruns/${now:%Y-%m-%d_%H-%M-%S}
  subdir: ${hydra.job.num}_${planner}_${scene}_${seed}
job:
  chdir: false
callbacks:
  summary:
    _target_: graspkit.tasks.sim.bench.SimSummary
