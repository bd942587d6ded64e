# Scene parsing for grasping (Image Processing for Robotic Manipulation): object classifiers
# under the paper's protocol; segmentation settings are exported for predict.py scenes.
name: scene
runner:
  _target_: graspkit.tasks.scene.runner.SceneTask
  segmentation:
    # auto: the depth variant when a depth image is given (RGB-D .npz), else the paper's edges
    variant: auto
    crop_margin: 0.1
    edge:  # the paper's pipeline (perception/segmentation.py EdgeSegmenter)
      fudge: 0.5
      line_length: 3
      disk_radius: 2
      min_area: 100
      min_area_fraction: 0.002
      max_objects: 50
      blur_sigma: 0.0
      clear_border: false
    depth:  # beyond the paper, for textured tables (DepthSegmenter)
      min_height: 0.012
      max_height: 0.5
      plane_distance: 0.008
      ransac_iterations: 500
      disk_radius: 3
      close_radius: 9
      min_area: 400
      min_area_fraction: 0.002
      max_objects: 20
      seed: ${seed}
protocol:
  _target_: evaluation.protocols.BalancedHoldout
  train_fraction: 0.7
  n_repeats: 5
  seed: ${seed}
optimized_metric: eval/acc_mean
