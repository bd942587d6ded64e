"""The Cornell rectangle metric: a predicted grasp matches when its angle is within 30 degrees
(mod 180) of a ground-truth rectangle's and their Jaccard index (IoU) exceeds 0.25.

The IoU of two convex quadrilaterals is OpenCV's `intersectConvexConvex` (exact polygon
clipping); Cornell's hand-labelled rectangles are only nearly rectangular, so each is taken as
the convex hull of its four corners.
"""

from __future__ import annotations

import cv2
import numpy as np

from perception.grasp2d import grasp_to_rect, rect_to_grasp


def _hull(corners: np.ndarray) -> np.ndarray:
    return cv2.convexHull(np.asarray(corners, dtype=np.float32).reshape(-1, 1, 2))


def rect_iou(a: np.ndarray, b: np.ndarray) -> float:
    """Jaccard index of two (4, 2) corner sets (convex quadrilaterals)."""
    ha, hb = _hull(a), _hull(b)
    area_a, area_b = abs(cv2.contourArea(ha)), abs(cv2.contourArea(hb))
    if area_a <= 0 or area_b <= 0:
        return 0.0
    inter, _ = cv2.intersectConvexConvex(ha, hb)
    inter = max(float(inter), 0.0)
    return inter / (area_a + area_b - inter)


def angle_difference(a: float, b: float) -> float:
    """|a - b| for grasp angles in radians, modulo a half turn: in [0, pi/2]."""
    d = abs(a - b) % np.pi
    return float(min(d, np.pi - d))


def grasp_matches(grasp: np.ndarray, truth: np.ndarray, max_angle_deg: float = 30.0, min_iou: float = 0.25) -> bool:
    """One predicted grasp [x, y, angle, length, jaw, ...] against the ground-truth rectangles
    (R, 4, 2): True when any of them is within the angle and above the IoU."""
    pred = grasp_to_rect(*np.asarray(grasp, dtype=np.float64)[:5])
    for rect in np.asarray(truth, dtype=np.float64).reshape(-1, 4, 2):
        if angle_difference(grasp[2], rect_to_grasp(rect)[2]) <= np.radians(max_angle_deg) and rect_iou(pred, rect) > min_iou:
            return True
    return False


def image_hits(grasps: np.ndarray, truth: np.ndarray, k: int = 5, **rule) -> tuple[bool, bool]:
    """(the top-1 grasp matches, any of the top-k grasps matches) for one image."""
    grasps = np.asarray(grasps).reshape(-1, 6)
    hits = [grasp_matches(g, truth, **rule) for g in grasps[:k]]
    return bool(hits[:1] and hits[0]), bool(any(hits))
