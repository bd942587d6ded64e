"""Planar grasp detection on the Cornell Grasping Dataset (GG-CNN, GR-ConvNet and ours)."""

from graspkit.registry import TaskSpec

SPEC = TaskSpec(
    name="grasp2d",
    title="planar grasp detection on Cornell: quality / angle / width maps (GG-CNN2, GR-ConvNet, U-Net)",
    paper="GG-CNN (Morrison et al., RSS 2018) and GR-ConvNet (Kumra et al., IROS 2020)",
    inputs=("image",),
    protocol="Cornell folder 01, image-wise 5-fold CV, rectangle metric (30 deg, IoU > 0.25); mean ± std over folds",
    options=("depth", "camera"),
    smoke=("data.max_images=12", "data.crop=64", "data.image_height=96", "data.width_norm=32",
           "task.protocol.n_splits=3", "task.runner.overlays=2"),
    example="data/cornell/01/pcd0101r.png",
)
