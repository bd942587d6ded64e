"""The scene task's classical core on real images: segmentation (coins.png, rgbd_tabletop),
region properties against scikit-image, grasp poses with known answers."""

import glob
import math

import numpy as np
import pytest
from skimage import data as skdata
from skimage.measure import regionprops

from graspkit.tasks.scene.predictor import make_segmenter
from perception.geometry import make_transform
from perception.grasp_pose import CameraConfig, object_depth, planar_grasp, robot_grasp
from perception.regionprops import region_props
from perception.segmentation import DepthSegmenter, EdgeSegmenter
from tests.helpers import ROOT

TABLETOP = sorted(glob.glob(str(ROOT / "data" / "rgbd_tabletop" / "*.npz")))


@pytest.fixture(scope="module")
def coins_rgb():
    return np.repeat(skdata.coins()[:, :, None], 3, axis=2)


def test_coins_are_counted_one_by_one(segmentation_cfg, coins_rgb):
    # coins.png shows 24 separate coins (4 rows of 6); the paper's pipeline with the configured
    # parameters must find each as its own component, none merged, no noise blobs.
    seg = make_segmenter(segmentation_cfg, has_depth=False)(coins_rgb)
    assert len(seg.instances) == 24
    areas = np.array([i.area for i in seg.instances])
    assert areas.min() > 0.4 * np.median(areas) and areas.max() < 2.0 * np.median(areas)


def test_edge_stages_are_kept(coins_rgb):
    seg = EdgeSegmenter(keep_stages=True)(coins_rgb)
    assert set(seg.stages) == {"edges", "dilated", "filled", "opened"}
    # each stage only adds (dilation, filling) or removes (opening) pixels
    assert seg.stages["dilated"].sum() >= seg.stages["edges"].sum()
    assert seg.stages["filled"].sum() >= seg.stages["dilated"].sum()
    assert seg.stages["opened"].sum() <= seg.stages["filled"].sum()


@pytest.mark.parametrize("path", TABLETOP, ids=lambda p: p.rsplit("/", 1)[-1])
def test_tabletop_object_is_one_component(segmentation_cfg, path):
    capture = np.load(path, allow_pickle=False)
    seg = make_segmenter(segmentation_cfg, has_depth=True)(capture["rgb"], capture["depth"], capture["K"])
    assert len(seg.instances) == 1
    inst = seg.instances[0]
    # the object stands on the table in the middle band of the image, well inside the frame
    x, y, w, h = inst.bbox
    assert 3000 < inst.area < 60000 and 150 < x + w / 2 < 500 and 100 < y + h / 2 < 420


def test_depth_segmenter_needs_depth(coins_rgb):
    from graspkit.errors import GraspkitError

    with pytest.raises(GraspkitError, match="needs a depth image"):
        DepthSegmenter()(coins_rgb)


def _skimage_reference(mask):
    r = regionprops(mask.astype(np.uint8))[0]
    deg = math.degrees(r.orientation) - 90.0  # skimage: from the row axis; ours: from the x-axis
    deg = (deg + 90.0) % 180.0 - 90.0
    return r, (90.0 if deg == -90.0 else deg)


def _real_masks(coins_rgb):
    masks = [i.mask for i in EdgeSegmenter()(coins_rgb).instances[:6]]
    for path in TABLETOP[:4]:
        c = np.load(path)
        masks += [i.mask for i in DepthSegmenter()(c["rgb"], c["depth"], c["K"]).instances]
    return masks


def test_region_props_agree_with_skimage(coins_rgb):
    for mask in _real_masks(coins_rgb):
        ours = region_props(mask)
        ref, ref_deg = _skimage_reference(mask)
        assert ours.area == ref.area
        assert np.allclose(ours.centroid[::-1], ref.centroid, atol=1e-6)
        assert abs(ours.major_axis - ref.axis_major_length) < 1e-6
        assert abs(ours.minor_axis - ref.axis_minor_length) < 1e-6
        d = abs(ours.orientation_deg - ref_deg)
        assert min(d, 180 - d) < 1e-6
        y0, x0, y1, x1 = ref.bbox
        assert ours.bbox == (x0, y0, x1 - x0, y1 - y0)


@pytest.mark.parametrize("angle", [0.0, 30.0, 60.0, -45.0, 90.0])
def test_orientation_convention_on_a_drawn_bar(angle):
    # A 120 x 20 bar whose long side rises `angle` degrees above the image x-axis on screen.
    import cv2

    mask = np.zeros((300, 300), np.uint8)
    box = cv2.boxPoints(((150.0, 150.0), (120.0, 20.0), -angle))  # OpenCV: clockwise on screen
    cv2.fillPoly(mask, [np.round(box).astype(np.int32)], 1)
    p = region_props(mask.astype(bool))
    d = abs(p.orientation_deg - angle)
    assert min(d, 180 - d) < 1.0
    assert abs(p.max_length - 121) < 3 and abs(p.min_length - 21) < 3
    g = planar_grasp(p)
    d = abs(g["theta_deg"] - (angle + 90))
    assert min(d % 180, 180 - d % 180) < 1.0 and g["width_px"] == p.min_length


def test_robot_grasp_known_answer():
    # Camera 1 m above the robot base origin looking straight down (camera z = -base z,
    # camera x = base x, camera y = -base y). A horizontal bar at the principal point, 40 px
    # across, on a table 1 m away: the gripper goes to the base origin, jaws along base y,
    # approaching downwards, opening 40 px * 1 m / 500 px = 8 cm.
    K = np.array([[500.0, 0, 320], [0, 500.0, 240], [0, 0, 1]])
    R = np.diag([1.0, -1.0, -1.0])
    camera = CameraConfig.from_dict({"K": K, "T_base_camera": make_transform(R, [0, 0, 1.0]), "table_depth": 1.0})
    mask = np.zeros((480, 640), bool)
    mask[220:261, 260:381] = True  # 121 x 41 px, centred on (320, 240)
    grasp = planar_grasp(region_props(mask))
    pose = robot_grasp(grasp, object_depth(mask, None, camera), camera)
    assert np.allclose(pose["position_m"], [0, 0, 0], atol=1e-9)
    Rg = np.array(pose["rotation"])
    assert np.allclose(Rg[:, 2], [0, 0, -1], atol=1e-9)  # approach: down
    assert np.allclose(np.abs(Rg[:, 0]), [0, 1, 0], atol=1e-9)  # closing across the bar
    assert abs(pose["width_m"] - 41 / 500) < 1e-9
    assert np.isclose(np.linalg.det(Rg), 1.0)
    q = np.array(pose["quaternion_xyzw"])
    assert np.isclose(np.linalg.norm(q), 1.0)


def test_robot_grasp_on_a_real_capture(segmentation_cfg):
    c = np.load(ROOT / "data" / "rgbd_tabletop" / "red_mug.npz")
    inst = make_segmenter(segmentation_cfg, True)(c["rgb"], c["depth"], c["K"]).instances[0]
    camera = CameraConfig.from_dict({"K": c["K"], "T_base_camera": np.eye(4)})
    pose = robot_grasp(planar_grasp(region_props(inst.mask)), object_depth(inst.mask, c["depth"], camera), camera)
    z = pose["position_m"][2]
    assert 0.35 < z < 0.9  # the sensor's range on this table
    assert 0.05 < pose["width_m"] < 0.2  # a mug, grasped across (handle included)


def test_bad_camera_transform_is_refused():
    from graspkit.errors import GraspkitError

    with pytest.raises(GraspkitError, match="rigid"):
        CameraConfig.from_dict({"K": np.eye(3), "T_base_camera": np.diag([2.0, 1, 1, 1])})


def test_perception_report_runs_on_the_real_data():
    from scripts.perception_report import report

    text = report(None)
    assert "**24** components" in text
    rows = [line for line in text.splitlines() if line.startswith("| ") and not line.startswith("| capture")]
    assert len(rows) == 10 and all(r.split(" | ")[2] == "1" for r in rows)  # one depth component each


def _table_scene():
    """A 0.75 m table seen straight down; two boxes touching side by side (5 and 8 cm tall,
    different colours), and a box hanging 15 cm above the table at the image border."""
    h, w = 240, 320
    K = np.array([[300.0, 0, (w - 1) / 2], [0, 300.0, (h - 1) / 2], [0, 0, 1]])
    depth = np.full((h, w), 0.75, np.float32)
    rgb = np.full((h, w, 3), 150, np.uint8)
    depth[80:160, 60:120], rgb[80:160, 60:120] = 0.70, (200, 40, 40)
    depth[80:160, 120:180], rgb[80:160, 120:180] = 0.67, (40, 40, 200)
    depth[0:50, 250:320], rgb[0:50, 250:320] = 0.60, (90, 90, 90)
    truth = np.zeros((h, w), int)
    truth[80:160, 60:120], truth[80:160, 120:180] = 1, 2
    return rgb, depth, K, truth


def test_clutter_options_split_touching_objects_and_drop_a_floating_border_box():
    from evaluation.instances import score

    rgb, depth, K, truth = _table_scene()
    plain = DepthSegmenter(min_area=100)(rgb, depth, K).instances
    assert len(plain) == 2  # the touching boxes as one blob, and the hanging box
    seg = DepthSegmenter(min_area=100, workspace=True, split="watershed")(rgb, depth, K).instances
    s = score([i.mask for i in seg], truth)
    assert len(seg) == 2 and s.spurious == 0 and s.iou75 == 1.0
    with pytest.raises(Exception, match="split must be none or watershed"):
        DepthSegmenter(split="graphcut")


def test_fill_depth_fills_near_holes_only():
    from perception.segmentation import fill_depth

    d = np.full((40, 40), 0.8, np.float32)
    d[10, 10] = np.nan  # a dropout
    d[25:, :] = np.nan  # out of range: 15 rows of no reading
    out = fill_depth(d, radius=3)
    assert out[10, 10] == pytest.approx(0.8) and np.isfinite(out[:27]).all() and np.isnan(out[30:]).all()
    assert np.isfinite(fill_depth(d, None)).all()


def test_nearest_pixel_fill_and_growth_match_the_exact_edt_on_a_real_capture():
    """fill_depth and expand_labels (OpenCV's labelled distance transform) against scipy's exact
    EDT and skimage's expand_labels: the same pixels filled or grown (the exact distance decides),
    the same nearest value almost everywhere (near-ties may take the other)."""
    import cv2
    from scipy import ndimage
    from skimage.segmentation import expand_labels as skimage_expand

    from perception.image_io import read_rgbd
    from perception.segmentation import expand_labels, fill_depth

    depth = read_rgbd(TABLETOP[0])["depth"]
    holes = ~np.isfinite(depth)
    assert 0.05 < holes.mean() < 0.95
    dist, nearest = ndimage.distance_transform_edt(holes, return_distances=True, return_indices=True)
    ours = fill_depth(depth, 3)
    np.testing.assert_array_equal(np.isnan(ours), dist > 3)  # exactly the holes farther than 3 px stay
    exact = cv2.medianBlur(depth[tuple(nearest)].astype(np.float32), 5)  # the former scipy fill
    unfilled = cv2.medianBlur(np.nan_to_num(depth).astype(np.float32), 5)
    near = holes & (dist <= 3)
    same = np.isclose(ours[near], exact[near])
    assert same.mean() > 0.9, same.mean()  # 0.944 on this capture: the rest are near-ties
    assert not np.array_equal(ours[near], unfilled[near])  # the holes really took readings

    rng = np.random.default_rng(0)
    labels = ndimage.label(ndimage.binary_opening(rng.random((120, 160)) < 0.3, iterations=1))[0]
    for distance in (1, 2.5, 4, 9):
        mine, theirs = expand_labels(labels, distance), skimage_expand(labels, distance)
        np.testing.assert_array_equal(mine > 0, theirs > 0)
        assert (mine == labels)[labels > 0].all()
        assert (mine == theirs).mean() > 0.98, (distance, (mine == theirs).mean())


def test_gradient_is_numpys():
    from perception.segmentation import _gradient

    p = np.random.default_rng(0).normal(size=(30, 40)).astype(np.float32)
    for axis in (0, 1):
        np.testing.assert_array_equal(_gradient(p, axis), np.gradient(p, axis=axis))


def test_fill_holes_is_scipys_binary_fill_holes():
    from scipy import ndimage

    from perception.segmentation import fill_holes

    rng = np.random.default_rng(0)
    for density in (0.3, 0.5, 0.7):  # random masks: holes of every shape, touching the border or not
        mask = rng.random((60, 80)) < density
        np.testing.assert_array_equal(fill_holes(mask), ndimage.binary_fill_holes(mask))
    ring = np.zeros((20, 20), bool)
    ring[5:15, 5:15], ring[7:13, 7:13] = True, False
    assert fill_holes(ring)[7:13, 7:13].all() and not fill_holes(ring)[0].any()


@pytest.mark.parametrize("path", TABLETOP[:1], ids=lambda p: p.rsplit("/", 1)[-1])
def test_depth_segmenter_times_its_stages_and_is_deterministic(segmentation_cfg, path):
    """The profile the scene benchmark prints (ms per stage); one seed, the same masks."""
    capture = np.load(path, allow_pickle=False)
    segment = make_segmenter(segmentation_cfg, has_depth=True)
    first, again = (segment(capture["rgb"], capture["depth"], capture["K"]) for _ in range(2))
    assert {"hole filling", "plane fit", "object mask", "elevation map", "watershed", "merge rules",
            "table tests", "instances"} <= set(first.timings) and all(v >= 0 for v in first.timings.values())
    assert [i.bbox for i in first.instances] == [i.bbox for i in again.instances]
    assert all(np.array_equal(a.mask, b.mask) for a, b in zip(first.instances, again.instances))


def test_parts_join_where_the_depth_surface_runs_on():
    from perception.segmentation import merge_continuous

    labels = np.zeros((20, 40), np.int32)
    labels[5:15, 5:20], labels[5:15, 20:35] = 1, 2
    depth = np.full(labels.shape, 0.8, np.float32)
    assert set(np.unique(merge_continuous(labels, depth, 0.005))) == {0, 1}  # one surface: one object
    depth[:, 20:] = 0.75  # a 5 cm step between them: two objects
    np.testing.assert_array_equal(merge_continuous(labels, depth, 0.005), labels)
    depth[:, 20:] = 0.798
    assert merge_continuous(labels, depth, 0.001).max() == 2 and merge_continuous(labels, depth, 0.003).max() == 1


def test_parts_join_across_convex_edges_and_when_enclosed():
    from perception.segmentation import merge_convex, merge_enclosed

    labels = np.zeros((30, 60), np.int32)
    labels[5:25, 5:25], labels[5:25, 25:45] = 1, 2
    # a box edge: part 1 faces up (normal -z toward the camera), part 2 faces the side (+x) and
    # lies farther out in x and deeper: a convex edge
    points = np.zeros((30, 60, 3))
    points[..., 2] = 1.0
    points[:, 25:, 0], points[:, 25:, 2] = 0.1, 1.05
    normals = np.zeros((30, 60, 3))
    normals[..., 2] = -1.0
    normals[:, 25:] = [1.0, 0, 0]
    assert len(np.unique(merge_convex(labels, points, normals, 0.4))) == 2  # background + one part
    # the same seam seen as a valley (part 2's normal turned toward part 1): two objects
    normals[:, 25:] = [-1.0, 0, 0]
    assert len(np.unique(merge_convex(labels, points, normals, 0.4))) == 3
    # a part inside a ring joins the ring; a neighbour that only touches does not
    ring = np.zeros((30, 60), np.int32)
    ring[2:28, 2:28], ring[8:22, 8:22] = 1, 2
    ring[5:25, 28:40] = 3
    merged = merge_enclosed(ring, 0.35)
    assert (merged[8:22, 8:22] == 1).all() and (merged[5:25, 28:40] == 3).all()
