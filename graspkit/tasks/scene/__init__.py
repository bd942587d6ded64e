"""Scene parsing for grasping (Image Processing for Robotic Manipulation)."""

from graspkit.registry import TaskSpec

SPEC = TaskSpec(
    name="scene",
    title="scene parsing for grasping: segmentation, object classifier, region properties -> gripper pose",
    paper="image_processing_for_robotic_manipulation.txt",
    inputs=("image",),
    protocol="accuracy on the held-out 30% of class-balanced random splits, mean ± std over repeats",
    trusted_types=("models.scene_bovw.BoVWClassifier",),
    smoke=("data=trashnet", "data.max_side=96", "task.protocol.n_repeats=1", "data.classes=[glass,metal]"),
    example="data/trashnet_subset/metal/metal1.jpg",
)
