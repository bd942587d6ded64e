# @package _global_
# Which of Edge's quirks moves the figures: the antipodal sampler under protocol=edge with each quirk
# replaced by VGN's in turn (conf/quirk/), packed and pile, 40 rounds x 1 seed (the full protocol: cell=edge_*
# of experiment=sim_vgn). python simulate.py -m experiment=edge_quirks
defaults:
  - override /hydra/launcher: local_parallel

hydra:
  sweeper:
    params:
      quirk: none,time_step,objects,fingers,approach,packed_scale,no_grasp_views
      cell: edge_packed,edge_pile
  sweep:
    dir: ${paths.log_dir}/edge_quirks
    subdir: ${hydra.job.num}_${planner}_${hydra:runtime.choices.quirk}_${scene}

planner: antipodal
rounds: 40
seed: 0
pictures: false
