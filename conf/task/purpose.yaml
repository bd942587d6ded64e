# Purpose-based grasp maps (Object Purpose Based Grasping) on UMD-i.
name: purpose
runner:
  _target_: graspkit.tasks.purpose.runner.PurposeTask
  grid_cols: 64  # the paper's 64 x 48 grid
  grid_rows: ${rows_for_cols:${.grid_cols}}  # 48: 4:3 like the images
  threshold: 0.5  # on the max-normalised probability map: grasp cells
  min_fraction: 0.5  # a ground-truth cell is a grasp cell when half of it is covered
  overlays: true  # PNGs of predicted vs. true grasp maps (last round) in overlays/
protocol:
  _target_: evaluation.protocols.CategoryHalves
  n_rounds: 4
  seed: ${seed}
optimized_metric: ${oc.select:model.optimized_metric,eval/grasp_fpfn_mean}
