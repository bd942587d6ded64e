"""Purpose-based grasp maps (Object Purpose Based Grasping) on UMD-i."""

from graspkit.registry import TaskSpec

SPEC = TaskSpec(
    name="purpose",
    title="purpose-based grasp maps on UMD-i (shape context + OvA SVM; 51-d features + GLM; U-Net)",
    paper="object_purpose_based_grasping.txt",
    inputs=("image",),
    protocol="UMD-i, 4 rounds of random category halves; rates in %, mean ± std over rounds",
    trusted_types=("models.purpose_classical.PurposeSVM", "models.purpose_classical.GraspGLM"),
    legacy_names=("affordance",),  # exports written before the task had one name
    smoke=("task.protocol.n_rounds=1", "data.categories=[hammer,knife,mug,spoon]", "data.max_side=160",
           "task.runner.overlays=false"),
    example="data/umd_i/examples/hammer_01_00000106_rgb.jpg",
)
