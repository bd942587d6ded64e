"""Open-set rejection and grasp collision flags of the scene task, by hand."""

import numpy as np
import pytest

from evaluation import open_set as osr
from graspkit.tasks.scene.predictor import jaw_collisions, jaw_regions


def test_threshold_accepts_the_asked_share_of_known_crops():
    known = np.array([[0.9, 0.1], [0.8, 0.2], [0.6, 0.4], [0.3, 0.7], [0.45, 0.55]])
    # confidences 0.9, 0.8, 0.6, 0.7, 0.55: the 20 % quantile accepts 4 of 5 (all but 0.55)
    t = osr.calibrate(known, accept_known=0.8)
    assert 0.55 < t <= 0.6
    assert (osr.confidence(known) >= t).sum() == 4
    with pytest.raises(ValueError):
        osr.calibrate(known, accept_known=0.0)


def test_open_set_scores_by_hand():
    known = np.array([[0.9, 0.1], [0.2, 0.8], [0.7, 0.3], [0.55, 0.45]])
    labels = np.array([0, 1, 1, 0])  # the third is confidently wrong, the fourth below threshold
    unknown = np.array([[0.5, 0.5], [0.95, 0.05]])  # one rejected, one accepted
    s = osr.open_set_scores(known, labels, unknown, threshold=0.6)
    assert s["known_accepted"] == 0.75 and s["known_acc"] == 0.5
    assert s["unknown_rejected"] == 0.5
    assert s["open_set_acc"] == pytest.approx(3 / 6) and s["open_set_balanced_acc"] == 0.5
    # confidences known 0.9, 0.8, 0.7, 0.55 vs unknown 0.5, 0.95: 4 + 0 of 8 pairs ranked right
    assert s["auroc"] == pytest.approx(4 / 8)


def test_calibration_halves_split_each_class():
    labels = np.array([0] * 6 + [1] * 4)
    cal, ev = osr.calibration_halves(labels, seed=0)
    assert set(cal) | set(ev) == set(range(10)) and not set(cal) & set(ev)
    assert np.bincount(labels[cal]).tolist() == [3, 2]


def test_jaws_flag_a_neighbour_under_a_finger():
    labels = np.zeros((100, 160), np.int32)
    labels[40:60, 60:80] = 1  # the object: 20 px wide across x
    labels[40:60, 92:110] = 2  # a neighbour 12 px to its right
    labels[40:60, 5:15] = 3  # one far to the left
    grasp = {"x": 69.5, "y": 49.5, "theta_deg": 0.0, "width_px": 20.0}  # closing along x
    fingers = jaw_regions(grasp, labels.shape, finger_px=10, jaw_px=16, clearance_px=6)
    assert fingers[49, 69 + 16 + 5] and not fingers[49, 69] and not fingers[20, 69 + 16 + 5]
    assert jaw_collisions(grasp, labels, 1, finger_px=10, jaw_px=16, clearance_px=6) == [2]
    assert jaw_collisions(grasp, labels, 1, finger_px=10, jaw_px=16, clearance_px=0) == []  # fingers end at x = 89.5
    turned = {**grasp, "theta_deg": 90.0}  # closing along the rows: the fingers land on free table
    assert jaw_collisions(turned, labels, 1, finger_px=10, jaw_px=16, clearance_px=6) == []


@pytest.mark.parametrize("kwargs, match", [
    ({"open_set": {"accept_known": 1.5}}, "accept_known must be in"),
    ({"open_set": {"accept_known": 0.95, "unknown": "/no/such/folder"}}, "image folder not found"),
    ({"clutter": {"scenes": "abc"}}, "scenes must be a whole number"),
    ({"clutter": {"scenes": 2, "meshes": "tset"}}, "meshes must be train or test"),
])
def test_scene_task_config_mistakes_fail_before_training(kwargs, match):
    from graspkit.errors import GraspkitError
    from graspkit.tasks.scene.runner import SceneTask

    with pytest.raises(GraspkitError, match=match):
        SceneTask(**kwargs)
