# Cornell Grasping Dataset: folder 01 vendored at half resolution (data/cornell/PROVENANCE.md);
# point root at a full copy (folders 01-10, with the pcdNNNN.txt clouds) for the whole dataset.
_target_: datamodules.cornell.CornellDataModule
task: grasp2d
description: "Cornell Grasping Dataset folder 01 (100 RGB images, 473 positive rectangles)"
name: cornell
root: ${paths.data_dir}/cornell
folders: null  # e.g. [1, 2]: only these folders
max_images: null  # the first N images (smoke runs)
use_depth: true  # RGB + depth where every image has its point cloud (folder 01 here has none: RGB)
image_height: 240  # images are scaled to this many rows: the nets' pixel scale (Cornell at half size)
crop: 176  # the central crop side the nets see (352 px of the original 640x480 images)
width_norm: 32.0  # the width map is the gripper opening / this (pixels of the crop; Cornell openings are 9-34 px here)
rotation_deg: 180.0  # training augmentation: rotation range (+-), applied to image and rectangles
zoom: [0.9, 1.1]
shift: 0.1  # fraction of the crop
flip: true
batch_size: 8
seed: ${seed}
num_workers: 0
