name: ggcnn2
task: grasp2d
description: "GG-CNN2 (Morrison et al. 2019), written from the paper: ~70k-parameter fully convolutional net"  # one line for train.py --help
paper: {eval/acc_top1_mean: 0.73}  # GG-CNN, image-wise, depth, whole Cornell dataset (published)
max_epochs: 30
module:
  _target_: models.grasp_maps.GraspMapModule
  _convert_: all
  _partial_: true
  arch: ggcnn2
  filters: [16, 16, 32, 16]  # the paper's widths
  loss: mse  # GG-CNN's loss on the four maps
  lr: 0.003  # peak of the one-cycle schedule (AdamW)
  weight_decay: 0.0
  jitter: 0.2  # colour jitter (brightness, contrast, saturation)
  init_from: null  # a grasp2d run folder or .ckpt to start from (sim pre-training: the same model and data.use_depth)
