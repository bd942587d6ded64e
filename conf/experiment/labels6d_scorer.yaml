# @package _global_
# Physics labels for the learned grasp scorer (models/grasp_scorer.py): VGN's world and hand with the
# real pre-grasp check (as experiment=labels6d), candidates from the vectorised cone sampler
# (perception/grasp_candidates.py), every attempt's contact on the approach recorded (the strict head's
# target), single objects beside the clutter; resumable, 4 scenes (192 executed grasps) a shard:
#   python simulate.py experiment=labels6d_scorer labels6d.shards=1000
defaults:
  - override /protocol: vgn_checked

mode: labels6d

labels6d:
  folder: ${paths.data_dir}/grasp6d/labels_scorer
  seed: 2  # scene seeds from 2,000,000 (labels/ holds seed 1's, labels_pads/ seed 0's)
  settings:
    sampler: cone
    kinds: [pile, packed, single, single_true]  # by seed: clutter, then one object at VGN's and at true scale
    best_share: 0.3  # the best collision-free candidates by the geometric score ...
    near_share: 0.2  # ... near-misses around them (up to 1 cm, 15 deg) ...
    depth_jitter: [-0.03, 0.02]  # ... and the rest uniform over all candidates, collisions included, moved U(-3, 2) cm along the approach
