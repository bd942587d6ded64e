# @package _global_
# Physics labels for the grasp scorer's strict head in graspkit's strict world (protocol=strict: its hand,
# true-scale YCB train meshes, any contact on the approach a failure, success = lifted 2 cm): one mesh a
# scene dropped at a random pose, candidates from the cone sampler; resumable, 4 scenes (192 grasps) a shard:
#   python simulate.py experiment=labels6d_strict labels6d.shards=500
defaults:
  - override /protocol: strict

mode: labels6d

labels6d:
  folder: ${paths.data_dir}/grasp6d/labels_strict
  seed: 3  # scene seeds from 3,000,000
  settings:
    sampler: cone
    kinds: [ycb_single]
    best_share: 0.3
    near_share: 0.2
    depth_jitter: [-0.03, 0.02]
