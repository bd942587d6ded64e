# 6-DoF grasps from a depth view: a volumetric grasp net on grasps labelled by physics (sim/labels6d.py).
name: grasp6d
runner:
  _target_: graspkit.tasks.grasp6d.runner.Grasp6DTask
  threshold: 0.5  # a held-out grasp counts as predicted successful at this quality (the validation figures)
  refit: false  # false: the export is the validated net (trained on the other 90 % of the scenes, as VGN's); true: a refit on every scene
  decode:  # the export's grasp selection (perception.grasp6d.DecodeConfig; VGN's post-processing)
    sigma: 1.0  # Gaussian smoothing of the quality volume (voxels)
    threshold: 0.9  # quality a listed grasp needs
    nms: 4  # non-maximum suppression window (voxels)
    min_width: 1.33  # openings outside [min_width, max_width] voxels are no grasp
    max_width: 9.33
    max_grasps: 10  # grasps listed at most, best first
    near_surface: 2  # voxels a grasp may lie from observed free space near a surface
  scorer:  # a grasp scorer export's planner (model=grasp_scorer; graspkit.tasks.grasp6d.predictor.ScorerPlanConfig)
    rule: auto  # the head that ranks: vgn (VGN's rule) | strict (no contact, lifted 2 cm) | auto (the benchmark protocol's; predict: vgn)
    threshold: 0.5  # grasps under this probability are not proposed (chosen on train rounds: docs/experiments/grasp6d.md)
    scored: 256  # candidates clear of observed space scored by the net, the best by the geometric score
    max_grasps: 10  # grasps listed at most, best first
    seed: 0  # the candidate draw of predict.py and graspkit serve (the benchmark draws from its round's stream)
protocol:
  _target_: evaluation.protocols.GroupHoldout
  test_size: 0.1  # held-out share of the labelled train scenes (every grasp of a scene on one side)
  seed: ${seed}
optimized_metric: eval/ap
