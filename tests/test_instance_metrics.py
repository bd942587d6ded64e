"""UOIS-style instance metrics (evaluation/instances.py) on hand-computed scenes."""

import numpy as np
import pytest

from evaluation.instances import average, score


def boxes(shape, *rects):
    """A label image with one instance per (y0, y1, x0, x1) rectangle."""
    lab = np.zeros(shape, int)
    for k, (y0, y1, x0, x1) in enumerate(rects, start=1):
        lab[y0:y1, x0:x1] = k
    return lab


def test_a_perfect_segmentation_scores_one_everywhere():
    true = boxes((40, 60), (5, 15, 5, 25), (20, 35, 30, 55))
    s = score(true.copy(), true)
    assert (s.overlap_p, s.overlap_r, s.overlap_f, s.boundary_f, s.iou75, s.spurious) == (1, 1, 1, 1, 1, 0)


def test_two_touching_objects_merged_into_one():
    # true: two 10 x 10 squares side by side; predicted: one 10 x 20 blob covering both
    true = boxes((30, 40), (10, 20, 5, 15), (10, 20, 15, 25))
    pred = boxes((30, 40), (10, 20, 5, 25))
    s = score(pred, true)
    # the blob matches one square: 100 of its 200 pixels, 100 of the 200 true pixels
    assert s.overlap_p == pytest.approx(0.5) and s.overlap_r == pytest.approx(0.5) and s.overlap_f == pytest.approx(0.5)
    assert s.iou75 == 0.0 and s.spurious == 0 and s.found == 1 and s.objects == 2


def test_a_spurious_object_lowers_precision_only():
    true = boxes((30, 40), (5, 15, 5, 15))
    pred = boxes((30, 40), (5, 15, 5, 15), (20, 25, 30, 35))  # + a 5 x 5 false object
    s = score(pred, true)
    assert s.overlap_r == 1.0 and s.overlap_p == pytest.approx(100 / 125) and s.spurious == 1 and s.iou75 == 1.0


def test_iou_threshold_and_boundary_tolerance():
    true = boxes((40, 40), (10, 30, 10, 30))  # 20 x 20
    pred = boxes((40, 40), (10, 30, 11, 31))  # shifted by one pixel: IoU 380 / 420 = 0.905
    s = score(pred, true, tolerance=1)
    assert s.iou75 == 1.0 and s.boundary_f == 1.0  # every boundary pixel within 1 px of the other's
    far = boxes((40, 40), (10, 30, 16, 36))  # shifted by 6: IoU 280 / 520 = 0.54
    s = score(far, true, tolerance=1)
    assert s.iou75 == 0.0 and s.boundary_f < 0.7


def test_empty_scenes_and_averages():
    empty = np.zeros((10, 10), int)
    assert score(empty, empty).overlap_f == 1.0
    one = boxes((10, 10), (2, 5, 2, 5))
    missed = score(empty, one)
    assert missed.overlap_r == 0.0 and missed.overlap_f == 0.0 and missed.iou75 == 0.0
    avg = average([score(one, one), missed])
    assert avg["overlap_f"] == 0.5 and avg["scenes"] == 2 and avg["spurious"] == 0.0
    with pytest.raises(ValueError):
        average([])


def test_rendered_clutter_has_exact_labels_and_is_seeded():
    from perception.clutter import ClutterConfig, load_meshes, render_clutter
    from tests.helpers import ROOT

    meshes = load_meshes(sorted((ROOT / "data" / "ycb_meshes").glob("0[0-2]*.ply")))
    cfg = ClutterConfig(min_objects=4, max_objects=6, distractor="gripper")
    a, b = render_clutter(meshes, cfg, seed=3), render_clutter(meshes, cfg, seed=3)
    assert np.array_equal(a.labels, b.labels) and np.array_equal(a.rgb, b.rgb)
    assert 4 <= len(a.objects) <= 6 and set(np.unique(a.labels)) <= set(range(len(a.objects) + 1))
    assert a.rgb.shape == (480, 640, 3) and a.depth.shape == (480, 640) and np.isfinite(a.depth).mean() > 0.8
    # every visible object pixel lies above the table plane z = 0 of the world (depth consistent)
    from perception.geometry import backproject

    pts = backproject(a.depth, a.K)
    world = pts @ a.T_world_camera[:3, :3].T + a.T_world_camera[:3, 3]
    on = (a.labels > 0) & np.isfinite(a.depth)
    assert np.nanmedian(world[on][:, 2]) > 0.005
    assert score(a.labels, a.labels).overlap_f == 1.0


def test_tabletop_scores_the_best_match_and_counts_the_rest_spurious():
    from graspkit.tasks.scene.clutter import tabletop_scores

    truth = np.zeros((10, 10), bool)
    truth[2:6, 2:6] = True  # 16 pixels
    half = np.zeros_like(truth)
    half[2:6, 2:4] = True  # 8 of them: IoU 0.5
    other = np.zeros_like(truth)
    other[8:, 8:] = True
    assert tabletop_scores([truth.copy()], truth) == (1.0, 0)
    assert tabletop_scores([other, half], truth) == (0.5, 1)
    assert tabletop_scores([other], truth) == (0.0, 1)  # the object missed, something else found
    assert tabletop_scores([], truth) == (0.0, 0)


def test_the_default_segmenter_on_the_labelled_real_captures(tmp_path):
    """The 10 real rgbd_tabletop captures against their vendored masks: the regression guard of
    the scene task's default (mean IoU 0.896, every capture >= 0.80, nothing spurious, measured)."""
    from omegaconf import OmegaConf

    from graspkit.tasks.scene.clutter import _tabletop
    from graspkit.tasks.scene.predictor import make_segmenter
    from tests.helpers import ROOT, compose_train

    cfg = compose_train(tmp_path, "task=scene")
    seg = OmegaConf.to_container(cfg.task.runner.segmentation, resolve=True)
    m = _tabletop(ROOT / "data" / "rgbd_tabletop", make_segmenter({**seg, "variant": "depth"}, has_depth=True),
                  tmp_path, "depth", "")
    assert m["eval/clutter/depth/tabletop/labelled"] == 10
    assert m["eval/clutter/depth/tabletop/min_iou"] >= 0.80 and m["eval/clutter/depth/tabletop/mean_iou"] >= 0.88
    assert m["eval/clutter/depth/tabletop/spurious"] == 0
    assert (tmp_path / "tabletop.csv").read_text().count("\n") == 11
