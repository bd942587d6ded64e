"""Randomized rendering of cluttered tables (perception/clutter.py RandomizeConfig): the sensor
models' signatures on hand-built depth images, distractors that are never objects, and the
calibrated renderer left as it was."""

import numpy as np
import pytest

from perception.sensors import active_stereo, structured_light
from tests.helpers import ROOT

FX = 500.0


def _step(near=0.6, far=0.9, shape=(20, 60), at=30):
    d = np.full(shape, far, np.float32)
    d[:, :at] = near
    return d


def test_structured_light_quantizes_disparity_and_shadows_the_far_side_of_a_step():
    d = _step()
    out = structured_light(d, FX, np.random.default_rng(0))
    disparity = FX * 0.075 / out[np.isfinite(out)]
    assert np.allclose(disparity * 8, np.round(disparity * 8), atol=1e-3)  # 1/8 px steps
    jump = FX * 0.075 / 0.6 - FX * 0.075 / 0.9  # 20.8 px of disparity
    row = out[5]
    assert np.isfinite(row[:30]).all()  # the near side is lit
    assert np.isnan(row[30:30 + int(np.ceil(jump))]).all() and np.isfinite(row[30 + int(np.ceil(jump)):]).all()


def test_active_stereo_flies_pixels_between_the_surfaces_of_a_step():
    d = _step()
    out = active_stereo(d, FX, np.random.default_rng(0), dropout=0.0)
    edge = out[:, 29]
    between = (edge > 0.65) & (edge < 0.85)
    assert between.mean() > 0.4  # most rows have a flying pixel at the step
    far = out[:, 40:]
    assert abs(np.nanstd(far) - 0.9 ** 2 * 0.08 / (FX * 0.05)) < 0.001  # noise grows with z squared


@pytest.fixture(scope="module")
def meshes():
    from pathlib import Path

    from perception.clutter import load_meshes

    return load_meshes(sorted(Path(ROOT / "data" / "ycb_meshes").glob("0[0-1]*.ply"))[:6])


def test_randomized_scene_keeps_the_seeds_objects_and_labels_no_distractor(meshes):
    from perception.clutter import ClutterConfig, RandomizeConfig, render_clutter

    plain = render_clutter(meshes, ClutterConfig(), seed=0)
    arms = RandomizeConfig(distractors=("kuka", "franka"), sensors=("active_stereo",))
    rand = render_clutter(meshes, ClutterConfig(randomize=arms), seed=0)
    assert rand.objects == plain.objects  # the placement is the scene seed's
    assert not np.allclose(rand.K, plain.K) or not np.allclose(rand.T_world_camera, plain.T_world_camera)
    # the arm is in view, above the table, and never labelled an object
    from perception.geometry import backproject

    pts = backproject(rand.depth, rand.K)
    world = pts @ rand.T_world_camera[:3, :3].T + rand.T_world_camera[:3, 3]
    high = (world[..., 2] > 0.3) & np.isfinite(world[..., 2])  # the tallest mesh here is 21 cm
    assert high.sum() > 1000 and (rand.labels[high] == 0).all()


def test_every_distractor_kind_builds(meshes):
    from perception.clutter import distractor_meshes
    from perception.errors import GraspkitError

    rng = np.random.default_rng(0)
    for kind in ("wall", "gripper", "shelf", "bin", "kuka", "franka"):
        parts = distractor_meshes(kind, 0.45, 0.35, 0.7, rng)
        assert parts and all(v.shape[1] == 3 and f.shape[1] == 3 for v, f in parts), kind
    with pytest.raises(GraspkitError, match="unknown distractor"):
        distractor_meshes("robot", 0.45, 0.35, 0.7, rng)


def test_flat_and_long_objects_lie_against_others_and_leave_other_scenes_as_they_were():
    from perception.clutter import FLAT_LONG, ClutterConfig, load_meshes, place_objects

    names = ["002_master_chef_can", "004_sugar_box", "030_fork", "032_knife", "048_hammer"]
    meshes = load_meshes([ROOT / "data" / "ycb_meshes" / f"{n}.ply" for n in names])
    import hashlib

    digest = hashlib.sha1()  # the calibrated placements as they were before flat_long existed
    for seed in range(3):
        for n, v, _ in place_objects(meshes, ClutterConfig(), np.random.default_rng(seed)):
            digest.update(n.encode())
            digest.update(np.round(v.astype(np.float64), 4).tobytes())
    assert digest.hexdigest()[:16] == "734851d25584e322"
    for seed in range(3):
        plain = place_objects(meshes, ClutterConfig(), np.random.default_rng(seed), seed)
        off = place_objects(meshes, ClutterConfig(flat_long=0.0), np.random.default_rng(seed), seed)
        assert [(n, v.tobytes()) for n, v, _ in plain] == [(n, v.tobytes()) for n, v, _ in off]
        flat = place_objects(meshes, ClutterConfig(flat_long=1.0, min_objects=4, max_objects=4),
                             np.random.default_rng(seed), seed)
        assert flat and all(n.split("_")[0] in FLAT_LONG for n, _, _ in flat)
        assert all(np.ptp(v[:, 2]) < 0.05 for _, v, _ in flat)  # in their resting pose, not stood on end
        boxes = [(v[:, 0].min(), v[:, 1].min(), v[:, 0].max(), v[:, 1].max()) for _, v, _ in flat]
        for k, b in enumerate(boxes[1:], start=1):  # each later one within 5 mm of an earlier one
            gaps = [max(c[0] - b[2], b[0] - c[2], c[1] - b[3], b[1] - c[3]) for c in boxes[:k]]
            assert min(gaps) < 0.005


def test_heldout_flat_long_share_is_checked():
    from graspkit.tasks.scene.clutter import heldout_config
    from perception.errors import GraspkitError

    assert heldout_config({"heldout": {"flat_long": 0.3, "sensors": ["active_stereo"]}}).flat_long == 0.3
    for bad in ("many", 2.0, -0.1):
        with pytest.raises(GraspkitError, match="flat_long must be a share"):
            heldout_config({"heldout": {"flat_long": bad}})
