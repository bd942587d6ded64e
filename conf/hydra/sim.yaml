run:
  dir: ${paths.log_dir}/sim/runs/${now:%Y-%m-%d_%H-%M-%S}_${scene}
sweep:
  dir: ${paths.log_dir}/sim/multiruns/${now:%Y-%m-%d_%H-%M-%S}
  subdir: ${hydra.job.num}_${planner}_${scene}_${seed}
job:
  chdir: false
callbacks:
  summary:
    _target_: graspkit.tasks.sim.app.SimSummary
help:
  app_name: simulate
  header: |
    The physics benchmark: grasp planners through simulated clutter removal (PyBullet), and grasp labels
    from physics (mode=labels). `python simulate.py ...` and `graspkit sim ...` are this one app.
    One job:   simulate.py planner=antipodal protocol=vgn scene=packed view=side rounds=20 seed=0
    A table:   simulate.py -m experiment=sim_vgn        (sim_readme.md in the sweep folder)
    Labels:    simulate.py mode=labels labels.folder=logs/sim_labels labels.shards=30
