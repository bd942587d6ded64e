name: crop_cnn_scratch
task: scene
description: "beyond the paper: a small residual CNN on the crops, from scratch"  # one line for train.py --help
paper: {}
input_size: 64  # the CNN's input side: the data config's image_size follows it
module:
  _target_: models.crop_cnn.CropCNNModule
  _convert_: all
  _partial_: true
  backbone: scratch
  widths: [32, 64, 128, 256]
  dropout: 0.3
  lr: 0.003
  weight_decay: 0.0005
  label_smoothing: 0.1
  rotation_deg: 20.0
  scale: [0.75, 1.25]
  translate: 0.1
  jitter: 0.3
  fill: 1.0
  tta_flip: true
  front_end: oriented_gradients  # a fixed Sobel orientation-bin layer beside RGB; or learned (RGB only)
  members: 1  # > 1: an ensemble of independently initialised nets, mean softmax
  mixup: 0.0  # > 0: mixup with Beta(mixup, mixup) weights
max_epochs: 150  # the trainer's default; trainer.max_epochs=N overrides
