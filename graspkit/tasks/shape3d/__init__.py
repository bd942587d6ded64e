"""3D grasp typing (cognitive grasp planning, eigenshapes) on rendered captures of YCB meshes."""

from graspkit.registry import TaskSpec

SPEC = TaskSpec(
    name="shape3d",
    title="3D grasp typing: registration, plane removal, eigenshapes; PointNet",
    paper="cognitive_grasp_3d_grasp_types.txt",
    inputs=("mesh", "rgbd", "points"),
    protocol="rendered captures of real YCB meshes; accuracy, mean ± std over folds",
    trusted_types=("models.eigenshape.EigenshapeClassifier",
                   "sklearn.neural_network._stochastic_optimizers.AdamOptimizer"),  # eigenshape_mlp's MLP
    smoke=("data.objects=[003_cracker_box,025_mug,056_tennis_ball,030_fork,006_mustard_bottle,013_apple]",
           "data.capture.n_views=2", "data.capture.sweep_deg=30", "task.runner.unseen.n_splits=2",
           "task.runner.seen.n_repeats=1", "data.n_points=128", "data.cache_dir=${paths.root_dir}/.cache/shape3d_tests"),
    example="data/ycb_meshes/025_mug.ply",
)
