# @package _global_
# VGN's benchmark table (python simulate.py -m experiment=sim_vgn; make sim-vgn-table): every planner
# under VGN's protocol and with a real pre-grasp check, GIGA's side view and the Edge view, packed and
# pile on VGN's test sets, and the strict single-object column. VGN's own count, 100 rounds x 5 seeds:
#   python simulate.py -m experiment=sim_vgn rounds=100 'hydra.sweeper.params.seed=range(5)' hydra/launcher=slurm
defaults:
  - override /hydra/launcher: local_parallel

hydra:
  sweeper:
    params:
      planner: scorer,antipodal,random_x8,highest
      cell: vgn_side_packed,vgn_side_pile,vgn_edge_packed,vgn_edge_pile,vgn_checked_side_packed,vgn_checked_side_pile,vgn_checked_edge_packed,vgn_checked_edge_pile,edge_packed,edge_pile,strict_single
      seed: 0,1,2
  sweep:
    dir: ${paths.log_dir}/sim_vgn
    subdir: ${hydra.job.num}_${planner}_${sim.protocol.name}_${scene}_${view}_${seed}

rounds: 40  # per seed and cell
poses: 4  # strict single: random poses per test mesh and seed
pictures: false
