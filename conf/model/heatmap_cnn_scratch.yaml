name: heatmap_cnn_scratch
task: purpose
description: "beyond the paper: U-Net heatmaps (purposes, grasp map per purpose, regions)"  # one line for train.py --help
optimized_metric: eval/grasp_fpfn_mean
paper: {}
input_size: 64  # the CNN's input side: the data config's image_size follows it
max_epochs: 100
# U-Net trained from scratch: purposes (multi-label head), grasp map per purpose, region map per affordance.
module:
  _target_: models.heatmap_cnn.HeatmapCNNModule
  _convert_: all
  _partial_: true
  backbone: scratch
  base: 8
  depth: 3
  dropout: 0.2
  lr: 0.003
  weight_decay: 0.0001
  purpose_weight: 0.5
  region_weight: 0.5
  rotation_deg: 30.0
  scale: [0.8, 1.2]
  translate: 0.1
  jitter: 0.25
