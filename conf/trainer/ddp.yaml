# Data-parallel training: python train.py trainer=ddp trainer.devices=4 [trainer.num_nodes=2]
# (on CPUs: trainer.accelerator=cpu, gloo backend). Every fold and the final fit run under DDP.
defaults:
  - default

accelerator: auto
devices: 2
num_nodes: 1
strategy: ddp
sync_batchnorm: true
