# The tool part model (python train.py task=tool_parts, or experiment=tool_parts): the grasp6d task's
# PointNet segmenter of use / handover / neither per observed point of a real workshop tool, in folds by tool.
name: grasp6d
runner:
  _target_: graspkit.tasks.grasp6d.parts.ToolPartsTask
protocol:
  _target_: evaluation.protocols.ImageKFold
  n_splits: 7  # folds by tool: 2 of the 14 tools held out per fold, every tool held out once
  by_group: true
  seed: ${seed}
optimized_metric: eval/miou
