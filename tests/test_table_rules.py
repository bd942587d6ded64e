"""The depth segmenter's table rules and grouping on rendered tables from real YCB meshes: what
another robot's table brings (perception/table_rules.py; issue 40's failure modes): walls and
shelves beyond the table's edge, grippers and arms hanging over it, banded objects, a floor
around a small table."""

import numpy as np

from perception.segmentation import DepthSegmenter
from tests.helpers import ROOT


def test_workspace_keeps_objects_on_the_table_and_drops_a_wall_beyond_it():
    """A rendered table with a wall beyond its far edge: the table's footprint test drops the
    wall, and what the config's clutter settings find is on the table."""
    from evaluation.instances import score
    from perception.clutter import ClutterConfig, load_meshes, render_clutter

    meshes = load_meshes(sorted((ROOT / "data" / "ycb_meshes").glob("0[0-2]*.ply")))
    scene = render_clutter(meshes, ClutterConfig(min_objects=3, max_objects=4, distractor="wall", edge=0.0), seed=5)
    settings = dict(fill_holes=3, min_area=300, min_area_fraction=0.0, ransac_stride=2, workspace=True,
                    min_on_table=0.2, contact_height=0.08, split="watershed", depth_step=0.02, crease_deg=90.0,
                    convex=0.4, enclosed=0.35, grow=4)
    plain = DepthSegmenter(**{**settings, "workspace": False})(scene.rgb, scene.depth, scene.K).instances
    found = DepthSegmenter(**settings)(scene.rgb, scene.depth, scene.K).instances
    s = score([i.mask for i in found], scene.labels)
    off_table = lambda insts: sum((scene.labels[i.mask] > 0).mean() < 0.5 for i in insts)  # noqa: E731
    assert off_table(plain) >= 1 and off_table(found) == 0  # the wall
    assert s.spurious == 0 and s.overlap_f > 0.8


def test_a_gripper_hanging_over_the_table_is_not_an_object(segmentation_cfg):
    """A two-finger gripper on its forearm, in from the table's edge, its fingertips 5 cm over the
    table beside a mug (perception.clutter.hanging_gripper): the table's support rule
    (support_height 4 cm, judging everywhere) drops it and keeps the mug; without the rule (the
    default) it is kept, and so it is with the config's support_view_deg: it hangs almost straight
    below the camera, where a box standing on the table would look the same."""
    from perception.clutter import hanging_gripper
    from perception.render import load_mesh
    from sim.camera import camera_pose, render
    from sim.config import CameraConfig

    mug = load_mesh(ROOT / "data" / "ycb_meshes" / "025_mug.ply")
    v = np.asarray(mug.vertices, float)
    v = v - [v[:, 0].mean(), v[:, 1].mean(), v[:, 2].min()] + [0.1, -0.08, 0.0]
    posed = [(1, "025_mug", v, np.asarray(mug.triangles))]
    # a short forearm: all of it in view (at the image border the border rule would drop it anyway)
    arm = hanging_gripper(0.12, 0.12, np.random.default_rng(3), height=(0.05, 0.05), reach=(0.12, 0.12), forearm=0.02)
    cam = CameraConfig()
    T = camera_pose(cam, "overhead")
    scene = render(posed, cam, T, np.random.default_rng(0), extra=arm, noise="none")
    bare = render(posed, cam, T, np.random.default_rng(0), noise="none")
    gripper = np.isfinite(scene.depth) & (np.nan_to_num(np.abs(scene.depth - bare.depth), nan=1.0) > 0.01) & (scene.labels == 0)
    assert gripper.sum() > 2000  # it is in view
    depth_cfg = {**segmentation_cfg["depth"], "seed": 0}
    kinds = {}
    for name, cfg in (("with", {**depth_cfg, "support_height": 0.04, "support_view_deg": 0.0}), ("without", depth_cfg),
                      ("below the camera", {**depth_cfg, "support_height": 0.04})):
        found = DepthSegmenter(**cfg)(scene.rgb, scene.depth, scene.K).instances
        kinds[name] = (sum((i.mask & gripper).sum() > 0.5 * i.mask.sum() for i in found),
                       sum((scene.labels[i.mask] == 1).mean() > 0.5 for i in found))
    assert kinds["with"] == (0, 1) and kinds["without"][0] >= 1 and kinds["without"][1] == 1, kinds
    assert kinds["below the camera"] == kinds["without"], kinds


def test_a_banded_bottle_lying_on_the_table_is_one_segment(segmentation_cfg):
    """A mustard bottle lying on the table, painted in colour bands across its length (a cap, a
    label, a base): one segment with the config's settings, which split on geometry only; with colour
    edges in the watershed (colour_weight 1) the bands cut it apart."""
    from perception.clutter import ClutterConfig, RandomizeConfig, load_meshes, render_clutter

    meshes = load_meshes([ROOT / "data" / "ycb_meshes" / "006_mustard_bottle.ply"])
    rr = RandomizeConfig(sensors=("calibrated",), distractors=(), banded=1.0, camera_tilt_deg=(0.0, 20.0))
    scene = render_clutter(meshes, ClutterConfig(min_objects=1, max_objects=1, lying=1.0, touching=0.0, edge=0.0,
                                                 distractor="none", randomize=rr), seed=2)
    bottle = scene.labels == 1
    colours = np.unique(scene.rgb[bottle].astype(int) // 64, axis=0)
    assert bottle.sum() > 3000 and len(colours) > 2  # in view, and more than one colour
    depth_cfg = {**segmentation_cfg["depth"], "seed": 0}
    found = DepthSegmenter(**depth_cfg)(scene.rgb, scene.depth, scene.K).instances
    assert len(found) == 1 and (found[0].mask & bottle).sum() / (found[0].mask | bottle).sum() > 0.9
    by_colour = DepthSegmenter(**{**depth_cfg, "colour_weight": 1.0})(scene.rgb, scene.depth, scene.K).instances
    assert len(by_colour) > 1


def test_an_object_beyond_the_table_edge_is_not_an_object(segmentation_cfg):
    """A mug on a shelf board level with the table top, 5 cm beyond its edge: the table's footprint
    test drops it (its footprint lies outside the hull of the table's inliers), and keeps the mug on
    the table; without the table tests both are kept."""
    from perception.clutter import _box
    from perception.render import load_mesh
    from sim.camera import camera_pose, render
    from sim.config import CameraConfig

    mug = load_mesh(ROOT / "data" / "ycb_meshes" / "025_mug.ply")
    v0 = np.asarray(mug.vertices, float)
    v0 = v0 - [v0[:, 0].mean(), v0[:, 1].mean(), v0[:, 2].min()]
    tri = np.asarray(mug.triangles)
    posed = [(1, "025_mug", v0 + [0.0, -0.1, 0.0], tri)]
    half = 0.15
    board = _box((-0.3, half + 0.05, -0.02), (0.3, half + 0.35, 0.0))
    beyond = ((v0 + [0.05, half + 0.12, 0.0]).astype(np.float32), tri.astype(np.int32))
    cam = CameraConfig()
    scene = render(posed, cam, camera_pose(cam, "overhead"), np.random.default_rng(0), table_half=half,
                   extra=[board, beyond], noise="none")
    bare = render(posed, cam, camera_pose(cam, "overhead"), np.random.default_rng(0), table_half=half,
                  extra=[board], noise="none")
    other = np.nan_to_num(np.abs(scene.depth - bare.depth), nan=1.0) > 0.01
    assert other.sum() > 1000  # the mug beyond the edge is in view
    depth_cfg = {**segmentation_cfg["depth"], "seed": 0}
    counts = {}
    for name, cfg in (("tests", depth_cfg), ("none", {**depth_cfg, "workspace": False})):
        found = DepthSegmenter(**cfg)(scene.rgb, scene.depth, scene.K).instances
        counts[name] = (sum((i.mask & other).sum() > 0.5 * i.mask.sum() for i in found),
                        sum((scene.labels[i.mask] == 1).mean() > 0.5 for i in found))
    assert counts["tests"] == (0, 1) and counts["none"] == (1, 1), counts


def _mug(offset=(0.0, 0.0)):
    from perception.render import load_mesh

    mug = load_mesh(ROOT / "data" / "ycb_meshes" / "025_mug.ply")
    v = np.asarray(mug.vertices, float)
    v = v - [v[:, 0].mean(), v[:, 1].mean(), v[:, 2].min()] + [offset[0], offset[1], 0.0]
    return [(1, "025_mug", v, np.asarray(mug.triangles))]


def test_a_gripper_over_the_table_edge_is_not_an_object(segmentation_cfg):
    """A gripper on its forearm, in over the table's edge (not at the image border), its fingertips
    5 cm over the table: its footprint crosses the table's outline and nothing of it rests on the
    table, so the config's crossing rule drops it; the mug stays. Without the rule it is kept."""
    from perception.clutter import hanging_gripper
    from sim.camera import camera_pose, render
    from sim.config import CameraConfig

    half = 0.12
    arm = hanging_gripper(half, half, np.random.default_rng(0), height=(0.05, 0.05), reach=(0.06, 0.06), forearm=0.03)
    cam = CameraConfig()
    T = camera_pose(cam, "overhead")
    posed = _mug((-0.03, 0.02))
    scene = render(posed, cam, T, np.random.default_rng(0), table_half=half, extra=arm, noise="none")
    bare = render(posed, cam, T, np.random.default_rng(0), table_half=half, noise="none")
    gripper = np.isfinite(scene.depth) & (np.nan_to_num(np.abs(scene.depth - bare.depth), nan=1.0) > 0.01) & (scene.labels == 0)
    assert gripper.sum() > 2000 and not (gripper[0].any() or gripper[-1].any() or gripper[:, 0].any() or gripper[:, -1].any())
    depth_cfg = {**segmentation_cfg["depth"], "seed": 0}
    kinds = {}
    for name, cfg in (("rule", depth_cfg), ("without", {**depth_cfg, "crossing_height": 0.0})):
        found = DepthSegmenter(**cfg)(scene.rgb, scene.depth, scene.K).instances
        kinds[name] = (sum((i.mask & gripper).sum() > 0.5 * i.mask.sum() for i in found),
                       sum((scene.labels[i.mask] == 1).mean() > 0.5 for i in found))
    assert kinds["rule"] == (0, 1) and kinds["without"][0] >= 1 and kinds["without"][1] == 1, kinds


def test_the_table_is_the_nearest_large_plane_not_the_floor(segmentation_cfg):
    """A small table over a floor that fills most of the view from above: RANSAC alone fits the
    floor (the table and the mug on it are then 0.7 m up, beyond max_height, and nothing is found);
    the config's nearest_plane takes the table, and the mug is found."""
    from perception.clutter import _box
    from sim.camera import camera_pose, render
    from sim.config import CameraConfig

    cam = CameraConfig()
    floor = _box((-3, -3, -0.72), (3, 3, -0.7))
    scene = render(_mug(), cam, camera_pose(cam, "overhead"), np.random.default_rng(0), table_half=0.16,
                   extra=[floor], noise="none")
    table_px = (scene.labels == 0) & (np.abs(scene.depth - np.nanmin(scene.depth[scene.labels == 0])) < 0.05)
    assert (scene.labels == 0).sum() > 2 * table_px.sum()  # the floor is the larger plane
    depth_cfg = {**segmentation_cfg["depth"], "seed": 0}
    mug = scene.labels == 1
    for share, expect in ((0.0, 0), (depth_cfg["nearest_plane"], 1)):
        found = DepthSegmenter(**{**depth_cfg, "nearest_plane": share})(scene.rgb, scene.depth, scene.K).instances
        assert sum((i.mask & mug).sum() > 0.8 * mug.sum() for i in found) == expect, share
    # the learned segmenter's input heights come from the same plane choice
    from perception.instance_seg import table_height

    for share, at in ((0.0, 0.7), (depth_cfg["nearest_plane"], 0.0)):
        h = table_height(scene.depth, scene.K, nearest_plane=share)
        assert abs(float(np.nanmedian(h[table_px])) - at) < 0.02, share


def test_the_clutter_listing_names_a_floor_fit(segmentation_cfg):
    """scripts/clutter_baseline.py --list on randomized train render 15 (a camera high over a small
    table): without nearest_plane the segmenter's plane is the floor around the table and every
    object is missed, and the listing says so; with the config's rule it names neither, and it names
    the piece of the spoon lying flat (under 2 cm) that is all the segmenter found of it."""
    import yaml

    from perception.clutter import ClutterConfig, RandomizeConfig, load_meshes, mesh_split, render_clutter
    from scripts.clutter_baseline import explain

    meshes = load_meshes(sorted((ROOT / "data" / "ycb_meshes").glob("*.ply")))
    meshes = {k: meshes[k] for k in mesh_split(meshes)["train"]}
    data = yaml.safe_load((ROOT / "conf" / "task" / "scene.yaml").read_text())["runner"]["segmentation"]["learned"]["data"]
    cfg = ClutterConfig(randomize=RandomizeConfig(sensors=tuple(data["sensors"]), distractors=tuple(data["distractors"])))
    scene = render_clutter(meshes, cfg, seed=15)
    lines = {}
    for share in (0.0, segmentation_cfg["depth"]["nearest_plane"]):
        seg = DepthSegmenter(**{**segmentation_cfg["depth"], "seed": 0, "nearest_plane": share})
        lines[share] = explain(seg, [i.mask for i in seg(scene.rgb, scene.depth, scene.K).instances], scene)
    floor, table = lines.values()
    assert floor.startswith("plane fitted to the floor") and floor.count("(0.00)") >= 5, floor
    assert "plane fitted" not in table and table.count("(0.00)") <= 1, table
    assert "missed 031_spoon" in table and " of 031_spoon, " in table.partition("pieces: ")[2], table
