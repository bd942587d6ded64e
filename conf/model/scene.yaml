# The scene task's default model (train.yaml picks model=${task}): the pretrained crop CNN, which
# beats the paper's BoVW on every split of both datasets (README, experiment=paper_scene).
defaults:
  - crop_cnn
  - _self_
