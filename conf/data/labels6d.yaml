# 6-DoF grasps labelled by physics on VGN's train object sets (VGN's recipe). Make them first:
#   graspkit sim experiment=labels6d labels6d.shards=500
_target_: datamodules.grasp6d.Grasp6DDataModule
task: grasp6d
description: "6-DoF grasps labelled by physics on VGN's train sets (graspkit sim experiment=labels6d)"
name: labels6d
root:  # label folders, their scenes in this order (distinct scene seeds)
  - ${paths.data_dir}/grasp6d/labels_pads
  - ${paths.data_dir}/grasp6d/labels
resolution: 40  # TSDF voxels per side of the 0.30 m workspace (VGN's 40)
max_scenes: null  # the first this many scenes (null: all)
rule: vgn  # a label's success: vgn (VGN's rule) | lifted (and the object 2 cm over the table)
rotate: true  # VGN's augmentation: quarter turns about the vertical
batch_size: 16  # scenes per batch (each brings all its executed grasps)
seed: ${seed}
num_workers: 0
jobs: 2  # processes rebuilding the TSDFs from the records (once; cached)
cache_dir: ${paths.root_dir}/.cache/grasp6d
