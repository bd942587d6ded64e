name: grconvnet
task: grasp2d
description: "GR-ConvNet-style residual encoder-decoder (Kumra et al. 2020), written from the paper"  # one line for train.py --help
paper: {eval/acc_top1_mean: 0.977}  # GR-ConvNet, image-wise, RGB-D, whole Cornell dataset (published)
max_epochs: 30
quantize: int8  # the export serves the static INT8 net: Cornell top-1 0.13 against 0.11 fp32 on the 5 folds (docs/experiments/quantization.md)
module:
  _target_: models.grasp_maps.GraspMapModule
  _convert_: all
  _partial_: true
  arch: grconvnet
  channels: 16  # first width (residual blocks: 4x); the paper's 32 trains 3.4x slower on CPU (benchmark)
  residual_blocks: 5
  dropout: 0.1
  loss: smooth_l1  # GR-ConvNet's loss
  lr: 0.002
  weight_decay: 0.0
  jitter: 0.2
  init_from: null  # a grasp2d run folder or .ckpt to start from (sim pre-training: the same model and data.use_depth)
