# Grasps labelled by executing them in the physics benchmark's simulator (sim/labels.py): scenes
# of the train meshes, randomized renders, antipodal candidates. Make them first:
#   graspkit sim mode=labels labels.folder=logs/sim_labels labels.shards=40
_target_: datamodules.sim_grasps.SimGraspDataModule
task: grasp2d
description: "grasps labelled by physics: train-mesh scenes, randomized overhead RGB-D (graspkit sim mode=labels)"
name: sim_grasps
root: ${paths.log_dir}/sim_labels
max_images: null
use_depth: true  # RGB + the sensor's depth
min_positive: 1  # scenes with fewer successful grasps are left out
image_height: 240  # the overhead 640x480 renders at half size, as Cornell's
crop: 176  # 352 px of the render: the 30 cm workspace seen from 0.6 m
width_norm: 32.0
rotation_deg: 180.0
zoom: [0.9, 1.1]
shift: 0.1
flip: true
batch_size: 8
seed: ${seed}
num_workers: 0
