# The learned grasp scorer over sampled candidates (models/grasp_scorer.py); its data: data=grasp_candidates.
# Its planner: python simulate.py planner=scorer (the export in data/grasp6d/scorer_export).
name: grasp_scorer
task: grasp6d
description: "PointNet over each candidate's gripper-frame points (surface and unknown space marked): VGN-rule, strict-rule and failure-cause heads"
paper: {}  # PointNetGPD / GPD publish success rates, not validation figures
smoke:  # the contract test's tiny run
  - data=grasp_candidates
  - "data.root=[${paths.root_dir}/data/grasp6d/labels_scorer_smoke]"
  - data.batch_size=64
  - "data.cache_dir=${paths.root_dir}/.cache/grasp_scorer_tests"
max_epochs: 6
module:
  _target_: models.grasp_scorer.GraspScorerModule
  _convert_: all
  _partial_: true
  widths: [64, 64, 128]  # the per-point MLP's layers (PointNet), then a max over the points
  head: 128  # the heads' hidden layer
  dropout: 0.2
  lr: 0.002  # peak of the one-cycle schedule (AdamW)
  weight_decay: 0.0001
  strict_weight: 1.0  # loss weight of the strict head (on grasps whose record has the contact on the approach)
  cause_weight: 0.3  # loss weight of the failure-cause head
