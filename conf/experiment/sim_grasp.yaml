# @package _global_
# The physics benchmark's table (python simulate.py -m experiment=sim_grasp; make sim-table):
# every planner on packed and pile clutter removal and single objects, test meshes, two seeds.
defaults:
  - override /hydra/launcher: local_parallel

hydra:
  sweeper:
    params:
      planner: scene,ggcnn2,grconvnet,grasp_unet,grasp_unet_sim,ggcnn2_sim,grconvnet_sim,grasp_unet_simpre,random_x8,highest,random
      scene: packed,pile,single
      seed: 0,1
  sweep:
    dir: ${paths.log_dir}/sim_grasp

rounds: 15  # per seed and scene type: 30 rounds of 5 objects per planner and scene type
poses: 10  # per seed: 20 random poses of each test mesh in all
