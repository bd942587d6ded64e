# 6-DoF grasps labelled by physics as the grasp scorer's inputs: one per executed grasp, the points in its
# gripper frame marked observed surface or unknown space the swept hand enters (datamodules/grasp_scorer.py).
# Make labels first: python simulate.py experiment=labels6d_scorer labels6d.shards=500
_target_: datamodules.grasp_scorer.GraspScorerDataModule
task: grasp6d
description: "6-DoF grasps labelled by physics, as gripper-frame crops with unknown space marked (the grasp scorer's)"
name: grasp_candidates
root:  # label folders (distinct scene seeds); labels_scorer and labels_strict record the contact on the approach (the strict head)
  - ${paths.data_dir}/grasp6d/labels_pads
  - ${paths.data_dir}/grasp6d/labels
  - ${paths.data_dir}/grasp6d/labels_scorer
  - ${paths.data_dir}/grasp6d/labels_strict  # graspkit's strict world (YCB train meshes, its hand): the strict head only
candidates: {}  # perception.grasp_candidates.CandidateConfig fields (crop sizes, TSDF resolution); the export keeps them
max_scenes: null  # the first this many scenes (null: all)
batch_size: 256  # executed grasps per batch
turn: true  # augmentation: half the batch turned half a turn about the approach (the same grasp)
seed: ${seed}
num_workers: 0
jobs: 2  # processes rebuilding the inputs from the records (once; cached)
cache_dir: ${paths.root_dir}/.cache/grasp_scorer
