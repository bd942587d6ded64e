# @package _global_
# Cornell grasp detection, the three grasp-map nets on the same image-wise folds:
#   python train.py -m experiment=paper_grasp2d
defaults:
  - override /task: grasp2d

hydra:
  sweeper:
    params:
      model: ggcnn2,grconvnet,grasp_unet

# The same training budget for every model (30 epochs of 80 images): the models' own defaults differ.
trainer:
  max_epochs: 30
