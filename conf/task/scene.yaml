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
    depth:  # beyond the paper, for textured and cluttered tables (DepthSegmenter)
      min_height: 0.012  # m above the table plane
      max_height: 0.5
      plane_distance: 0.008  # RANSAC inlier distance (m)
      ransac_iterations: 500
      ransac_stride: 2  # the plane is fitted to every 2nd pixel of each row and column
      fill_holes: 3  # px: sensor dropouts this close to a reading take the nearest reading
      disk_radius: 3
      close_radius: 9
      min_area: 300  # px
      min_area_fraction: 0.0
      max_objects: 20
      seed: ${seed}
      # the table: only objects whose footprint lies min_on_table inside its polygon, and at the
      # image border only objects whose lowest visible points are within contact_height of it
      workspace: true
      min_on_table: 0.2
      contact_height: 0.08
      contact_quantile: 0.05
      roi: null  # optional camera-frame box [[x0, y0, z0], [x1, y1, z1]] (m) objects must be in
      # touching objects: watershed on depth steps, normal creases and colour edges (none: one
      # object per connected component), then parts joined across convex edges and enclosed parts
      split: watershed
      depth_step: 0.02  # m across 2 px
      crease_deg: 90.0
      colour_weight: 1.0
      seed_erosion: 4
      convex: 0.4
      enclosed: 0.35
      grow: 4  # px: each object takes back its lowest band (above grow_height)
      grow_height: 0.004
protocol:
  _target_: evaluation.protocols.BalancedHoldout
  train_fraction: 0.7
  n_repeats: 5
  seed: ${seed}
optimized_metric: eval/acc_mean
