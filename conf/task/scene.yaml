# Scene parsing for grasping (Image Processing for Robotic Manipulation): object classifiers
# under the paper's protocol; segmentation settings are exported for predict.py scenes.
name: scene
runner:
  _target_: graspkit.tasks.scene.runner.SceneTask
  _recursive_: false  # segmentation.learned holds configs the segmenter's training instantiates
  segmentation:
    # auto: the depth variant when a depth image is given (RGB-D .npz), else the paper's edges;
    # learned: the class-agnostic instance net below (RGB-D only)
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
      # a plane parallel to RANSAC's and nearer the camera, with this share of its inliers, is the
      # table (seen from high up, the floor around a table can be the largest plane in view)
      nearest_plane: 0.3
      # the table: only objects whose footprint lies min_on_table inside its polygon, and at the
      # image border only objects whose lowest visible points are within contact_height of it
      workspace: true
      min_on_table: 0.5
      contact_height: 0.08
      contact_quantile: 0.05
      # an object whose footprint crosses the table's outline (crossing_share of it outside) rests
      # on the table there: its lowest points within crossing_height (an arm over the edge does not)
      crossing_height: 0.04  # m (0 = off)
      crossing_share: 0.05
      # every object stands on the table: its lowest points (support_quantile) within support_height
      # of it, unless less than support_free of the ring around it is table (it rests on or hides behind others);
      # off: a ball hides its contact, and a depth sensor loses steep sides (docs/experiments/scene.md)
      support_height: 0.0  # m (0 = off)
      support_quantile: 0.01
      support_free: 0.8
      support_view_deg: 20.0  # ... and judges only parts seen this far from straight down (nearer, no sides are seen)
      roi: null  # optional camera-frame box [[x0, y0, z0], [x1, y1, z1]] (m) objects must be in
      # touching objects: watershed on depth steps and normal creases (none: one object per
      # connected component), then parts joined across convex edges and enclosed parts
      split: watershed
      depth_step: 0.02  # m across 2 px
      crease_deg: 90.0
      colour_weight: 0.0  # weight of colour edges in the watershed (0: a labelled bottle is one object)
      seed_erosion: 4
      convex: 0.4
      enclosed: 0.35
      continuous: 0.0  # m: join parts whose shared boundary's median depth step is below this (0 = off)
      grow: 4  # px: each object takes back its lowest band (above grow_height)
      grow_height: 0.004
    learned:  # beyond the paper: a U-Net with Panoptic-DeepLab heads on randomized renders
      path: null  # a trained segmenter folder; null: trained by the run (cached by these settings)
      workspace: true  # its objects also pass the depth section's table tests (footprint, border)
      cache_dir: ${paths.root_dir}/.cache/segmenter
      seed: ${seed}
      max_epochs: 15  # with the 2,000 whole images below at stride 4: about 35 min on 2 threads (docs/experiments/scene.md)
      progress: true
      trainer:  # the run's trainer settings (conf/trainer/: trainer=gpu trains it on the GPU)
        _target_: lightning.Trainer
        accelerator: ${trainer.accelerator}
        devices: ${trainer.devices}
        precision: ${oc.select:trainer.precision,32-true}
        deterministic: ${oc.select:trainer.deterministic,true}
      module:
        _target_: models.instance_seg.InstanceSegModule
        base: 16  # U-Net widths base x (1, 2, 4, 8, 8)
        depth: 4
        lr: 0.003
        weight_decay: 0.0001
        heat_weight: 200.0  # the centre heatmap's MSE weight (Panoptic-DeepLab)
        offset_weight: 1.0
      data:
        _target_: datamodules.clutter_renders.ClutterRenderData
        meshes_dir: ${paths.data_dir}/ycb_meshes
        scenes: 2000  # randomized renders of the train meshes
        val_scenes: 32
        seed: ${seed}
        # what the renders draw from; the held-out sensors and distractors (clutter.heldout) never appear
        sensors: [calibrated, structured_light]
        distractors: [wall, gripper, hanging, bin, kuka]
        plain_share: 0.25  # share of scenes from the calibrated renderer without randomization
        inputs: depth  # depth: the depth channels only (what transfers across rigs); rgbd: and RGB
        stride: 4  # the net sees the capture at a quarter of its resolution (160 x 120 of 640 x 480)
        crop: null  # whole images (random flips); [h, w]: random crops of that size
        batch_size: 8
        n_jobs: 2
        cache_dir: ${paths.root_dir}/.cache/clutter_renders
      decode:
        foreground: 0.5
        centre: 0.1  # heatmap peaks above this are object centres
        nms_px: 7
        min_area: 300  # px
        max_objects: 20
  # 'unknown' objects: below this confidence (max class probability) a crop is labelled unknown;
  # the threshold accepts accept_known of each split's held-out known crops (null: no rejection)
  open_set:
    accept_known: 0.95
    unknown: null  # a folder of class folders of other classes: open-set accuracy is measured on them
    unknown_classes: null  # which of its class folders (null: all)
    max_side: 256
  # the segmentation benchmark on rendered cluttered tables (scenes: 0 = off; experiment=scene_clutter)
  clutter:
    scenes: 0
    seed: 1000  # scene k is rendered with seed + k
    meshes: test  # the held-out YCB mesh families (perception.clutter.mesh_split)
    segmenters: [depth]  # the variants scored: depth (the rules above), learned
    test_every: 4
    meshes_dir: ${paths.data_dir}/ycb_meshes
    tabletop_dir: ${paths.data_dir}/rgbd_tabletop  # real captures with one object each (null: skip)
    overlays: 4
    # and as many randomized renders of the same meshes with sensor models and distractor kinds
    # held out of every choice (perception.clutter.RandomizeConfig; 0 = off)
    heldout_scenes: 0
    heldout:
      sensors: [active_stereo]  # RealSense-like; training renders use calibrated and structured_light
      distractors: [franka, shelf]  # training renders use wall, gripper, hanging, bin and kuka
      flat_long: 0.3  # a third of the objects flat or long (cutlery, marker, hammer), lying against another
  # the gripper's fingers in the image, for the collision flag of each grasp
  gripper:
    finger_px: 10  # finger thickness along the closing direction
    jaw_px: 16  # finger width across it
    clearance_px: 6  # extra opening on each side of the object
protocol:
  _target_: evaluation.protocols.BalancedHoldout
  train_fraction: 0.7
  n_repeats: 5
  seed: ${seed}
optimized_metric: eval/acc_mean
