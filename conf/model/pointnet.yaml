name: pointnet
task: shape3d
description: "beyond the paper: PointNet on the segmented merged cloud"  # one line for train.py --help
paper: {}
max_epochs: 200
quantize: int8  # the export serves the static INT8 net: unseen accuracy 0.7738 against 0.7739 fp32 (docs/experiments/quantization.md)
# PointNet (Linear layout) on the segmented partial merged cloud, from scratch.
module:
  _target_: models.pointnet.PointNetModule
  _convert_: all
  _partial_: true
  widths: [64, 128, 256]
  head: [128, 64]
  dropout: 0.4
  tnet: false
  lr: 0.002
  weight_decay: 0.0001
  rotate: true
  jitter: 0.01
  dropout_points: 0.2
  label_smoothing: 0.1
