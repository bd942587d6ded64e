"""6-DoF grasps from a depth view: a volumetric grasp network (VGN) and a learned scorer over sampled
candidates (model=grasp_scorer), both trained on physics labels."""

from graspkit.registry import TaskSpec

SPEC = TaskSpec(
    name="grasp6d",
    title="6-DoF grasps from a depth view: a learned scorer over sampled candidates and VGN's volumetric net, on physics labels",
    paper="VGN (Breyer et al., CoRL 2020); the benchmark: experiment=sim_vgn",
    inputs=("depth",),
    protocol="held-out train scenes: quality accuracy / precision / recall / AP at the executed grasps' voxels",
    options=("camera",),
    smoke=("data.root=${paths.root_dir}/data/grasp6d/labels_smoke", "data.batch_size=2", "data.jobs=1",
           "data.cache_dir=${paths.root_dir}/.cache/grasp6d_tests", "task.protocol.test_size=0.34"),
    example="data/grasp6d/examples/packed_train_0.npz",
)
