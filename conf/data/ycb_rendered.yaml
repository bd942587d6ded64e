# 60 labelled YCB meshes, each captured `captures_per_object` times by a rendered camera
# circling it (perception/render.py); reconstructions are cached in cache_dir by their settings.
_target_: datamodules.shape3d.Shape3DDataModule
task: shape3d
description: "60 labelled YCB meshes captured by a rendered RGB-D camera with calibrated noise"  # one line for train.py --help
name: ycb_rendered
mesh_dir: ${paths.data_dir}/ycb_meshes
labels: ${paths.data_dir}/ycb_meshes/grasp_types.csv
objects: null  # null = every labelled mesh
captures_per_object: 2
capture:
  sweep_deg: 90  # the paper's 90 and 180 degree sweeps
  n_views: 4  # 30 degrees apart at 90; use 7 at 180
  distance: 0.5
  elevation_deg: 35.0
  focal_px: 493.0
  depth_noise_a: 0.0014
  depth_noise_b: 0.0019
  hole_fraction: 0.05
registration:
  ransac_threshold: 0.01
  ransac_iterations: 500
  icp: true
segmentation:
  plane_distance: 0.005
  min_height: 0.006
  cluster_voxel: 0.004  # DBSCAN on 4 mm voxel centres: the same object clouds on every real capture, 15-30x faster
n_points: 512
keep_scale: false  # eigenshape images: the paper normalises size away; true keeps metric scale
point_scale: 0.1  # PointNet input: metres per unit (size kept: a cue to the grasp type); null = unit sphere
cache_dir: ${paths.root_dir}/.cache/shape3d
batch_size: 32
seed: ${seed}
