# @package _global_
# 6-DoF grasp labels from physics on VGN's train sets (sim/labels6d.py, VGN's recipe), in VGN's world
# with its hand and the real pre-grasp check; resumable, 4 scenes (about 190 executed grasps) a shard:
#   python simulate.py experiment=labels6d labels6d.shards=1000                 # one machine, both cores
#   python simulate.py -m experiment=labels6d 'labels6d.first=0,1000,2000' hydra/launcher=slurm
defaults:
  - override /protocol: vgn_checked

mode: labels6d
