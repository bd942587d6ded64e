# One GPU with mixed precision: python train.py trainer=gpu
defaults:
  - default

accelerator: gpu
devices: 1
precision: 16-mixed
deterministic: false  # cuDNN's fastest kernels are not deterministic
