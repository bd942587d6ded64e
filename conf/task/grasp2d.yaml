# Planar grasp detection on the Cornell Grasping Dataset: quality / angle / width maps.
name: grasp2d
runner:
  _target_: graspkit.tasks.grasp2d.runner.Grasp2DTask
  top_k: 5  # grasps read from each image's maps (the top-1 and any-of-top-k metrics)
  sigma: 1.0  # Gaussian filter on the quality and angle maps before the peaks (net-input pixels)
  min_distance: 10  # pixels between two listed grasps (net input)
  threshold: 0.1  # peaks below this quality are not listed (the best one always is)
  jaw_ratio: null  # a predicted rectangle's jaw = its opening x this; null: the training rectangles' median ratio (GG-CNN draws 0.5)
  max_angle_deg: 30.0  # the rectangle metric: angle within 30 degrees (mod 180) ...
  min_iou: 0.25  # ... and Jaccard index above 0.25 with one ground-truth rectangle
  overlays: 8  # PNGs of this many hits and as many misses in overlays/ (0: none)
  collapse_share: 0.5  # a final fit whose quality maps peak at one pixel on more than this share of the images is refitted with a new seed
protocol:
  _target_: evaluation.protocols.ImageKFold
  n_splits: 5  # image-wise 5-fold CV, as the papers
  seed: ${seed}
  by_group: false  # true: folds by Cornell folder (needs >= n_splits folders)
optimized_metric: eval/acc_top1_mean
