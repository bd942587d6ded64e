# @package _global_
# 6-DoF grasp labels from physics on VGN's train sets (sim/labels6d.py, VGN's recipe), in VGN's world
# with its hand and the real pre-grasp check; resumable, 4 scenes (about 190 executed grasps) a shard:
#   python simulate.py experiment=labels6d labels6d.shards=1000                 # one machine, both cores
#   python simulate.py -m experiment=labels6d 'labels6d.first=0,1000,2000' hydra/launcher=slurm
defaults:
  - override /protocol: vgn_checked

mode: labels6d

labels6d:
  seed: 1  # scene seeds from 1,000,000 (labels_pads, the first recipe's folder, holds seed 0's)
  settings:
    depth_jitter: [-0.04, 0.02]  # the uniform candidates moved along their approach by U(-4, 2) cm
