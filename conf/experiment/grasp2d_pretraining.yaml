# @package _global_
# Cornell from scratch against Cornell after pre-training on the physics labels, at one budget
# (experiment=paper_grasp2d's 30 epochs, image-wise 5-fold). Pre-train first (make cornell-pretrained):
#   python train.py task=grasp2d data=sim_grasps data.use_depth=false model=grasp_unet \
#     task.protocol.n_splits=2 trainer.max_epochs=20 hydra.run.dir=logs/sim_exports/grasp_unet_sim_rgb
#   python train.py -m experiment=grasp2d_pretraining
defaults:
  - paper_grasp2d
  - override /model: grasp_unet

hydra:
  sweeper:
    params:
      model: grasp_unet
      model.module.init_from: null,${paths.log_dir}/sim_exports/grasp_unet_sim_rgb

export: false
