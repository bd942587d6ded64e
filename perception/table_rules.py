"""The table rules of the depth segmenter (and of any segmenter's objects through
`DepthSegmenter.restrict`): which plane is the table, and which above-table parts are objects
on it: their footprint inside the table's outline, standing on it where they touch the image
border or cross the outline, optionally resting on it everywhere, and inside a workspace box or
mask. The settings are fields of `TableRules`, which `DepthSegmenter` extends, so a config's
`segmentation.depth` section holds them beside the segmenter's own."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy import ndimage

from perception.errors import GraspkitError


def disk(radius: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))


def box_of(mask: np.ndarray, margin: int) -> tuple[int, int, int, int]:
    """Rows y0:y1 and columns x0:x1 of the mask's bounding box grown by `margin`, in the image."""
    x, y, w, h = cv2.boundingRect(mask.astype(np.uint8))
    rows, cols = mask.shape
    return max(0, y - margin), min(rows, y + h + margin), max(0, x - margin), min(cols, x + w + margin)


def heights(points: np.ndarray, plane: np.ndarray) -> np.ndarray:
    """HxW float32 heights above the plane of HxWx3 points (NaN where a point is): every pixel
    through one product, the same values as the valid pixels' gather in a tenth of the time."""
    return (points.reshape(-1, 3) @ plane[:3] + plane[3]).astype(np.float32).reshape(points.shape[:2])


@dataclass
class TableRules:
    min_height: float = 0.012  # metres above the table plane
    max_height: float = 0.5
    plane_distance: float = 0.008  # RANSAC inlier distance (m)
    ransac_iterations: int = 500
    ransac_stride: int = 1  # fit the plane to every n-th pixel of each row and column
    seed: int = 0
    nearest_plane: float = 0.0  # a parallel plane max_height or more nearer the camera with this share of the plane's inliers is the table (0 = off)
    workspace: bool = False  # the table tests below on (the roi and roi_mask apply whenever set)
    roi: list | None = None  # box [[x0, y0, z0], [x1, y1, z1]] (m) objects' centres must lie in
    roi_frame: list | None = None  # 4x4 camera-to-box-frame transform (None: the box is in the camera frame)
    roi_mask: np.ndarray | None = None  # HxW bool: objects' centres on True pixels
    min_on_table: float = 0.5  # share of an object's pixels inside the table polygon
    contact_height: float = 0.03  # m: a border object's lowest pixels stand this close to the table
    contact_quantile: float = 0.05
    support_height: float = 0.0  # m (0 = off): every object's lowest points (support_quantile) stand this close to the table ...
    support_quantile: float = 0.01  # (a tall object seen from above shows little of its base)
    support_free: float = 0.8  # ... unless less than this share of the ring around it is table (it may rest on, or hide behind, others)
    crossing_height: float = 0.0  # m (0 = off): an object whose footprint crosses the table's outline (more than
    crossing_share: float = 0.05  # this share of it outside) must have its lowest points this close to the table
    support_view_deg: float = 0.0  # ... or its farthest point is seen nearer straight down than this (no sides seen there)

    def __post_init__(self):
        if self.roi is not None:
            box = np.asarray(self.roi, float)
            if box.shape != (2, 3) or not np.isfinite(box).all() or (box[0] > box[1]).any():
                raise GraspkitError("workspace box must be [[x0, y0, z0], [x1, y1, z1]] with x0 <= x1, y0 <= y1, z0 <= z1")
        if self.roi_frame is not None and np.shape(self.roi_frame) != (4, 4):
            raise GraspkitError("workspace box frame must be a 4x4 transform")

    def table(self, points: np.ndarray) -> np.ndarray:
        """The table plane of HxWx3 camera-frame points (NaN where no reading): RANSAC on every
        ransac_stride-th pixel; with `nearest_plane`, a plane parallel to it, more than max_height
        nearer the camera and with at least that share of its inliers is the table instead (seen from
        high up, the floor around a table can be the largest plane in view; a plane nearer than
        max_height, a forearm's or a box's top, is something on the table)."""
        from perception.cloud_segmentation import SegmentationConfig, table_plane

        valid = np.isfinite(points[..., 2])
        s = max(1, int(self.ransac_stride))
        sample = points[::s, ::s][valid[::s, ::s]]
        cfg = SegmentationConfig(plane_distance=self.plane_distance, plane_iterations=self.ransac_iterations, seed=self.seed)
        plane = table_plane(sample, cfg)
        for _ in range(2 if self.nearest_plane > 0 else 0):  # a table on a floor, a shelf board above it at most
            h = sample @ plane[:3] + plane[3]
            count = int((np.abs(h) < self.plane_distance).sum())
            above = sample[h > self.max_height]
            if len(above) < max(self.nearest_plane * count, 3):
                break
            nearer = table_plane(above, cfg)
            share = int((np.abs(above @ nearer[:3] + nearer[3]) < self.plane_distance).sum()) / max(count, 1)
            if share < self.nearest_plane or abs(float(nearer[:3] @ plane[:3])) < np.cos(np.radians(15)):
                break
            plane = nearer
        return plane

    def in_roi(self, labels: np.ndarray, points: np.ndarray) -> np.ndarray:
        out = labels.copy()
        if self.roi_mask is not None and np.shape(self.roi_mask) != labels.shape:
            raise GraspkitError(f"workspace mask is {np.shape(self.roi_mask)}, the image {labels.shape}")
        for k in np.unique(labels[labels > 0]):
            mask = labels == k
            ys, xs = np.nonzero(mask)
            cy, cx = int(np.median(ys)), int(np.median(xs))
            keep = True
            if self.roi_mask is not None:
                keep = bool(np.asarray(self.roi_mask, bool)[cy, cx])
            if keep and self.roi is not None:
                lo, hi = np.asarray(self.roi, float)
                centre = np.nanmedian(points[mask], axis=0)
                if self.roi_frame is not None:
                    T = np.asarray(self.roi_frame, float)
                    centre = T[:3, :3] @ centre + T[:3, 3]
                keep = bool(np.all(centre >= lo) and np.all(centre <= hi))
            if not keep:
                out[mask] = 0
        return out

    def on_table(self, labels: np.ndarray, points: np.ndarray, height: np.ndarray, plane: np.ndarray,
                 K: np.ndarray, stages: dict | None = None) -> np.ndarray:
        """Label image `labels` without the objects that fail the table tests (the footprint inside
        the table's outline, a border object standing on it, the crossing and support rules); the
        table's polygon goes into `stages` when one is given."""
        with np.errstate(invalid="ignore"):
            inliers = (np.abs(height) < 2 * self.plane_distance).astype(np.uint8)
        count, comp, stats, _ = cv2.connectedComponentsWithStats(inliers, connectivity=8)
        if count < 2:
            return labels
        table = comp == 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
        contours = cv2.findContours(table.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)[0]
        hull = cv2.convexHull(np.concatenate(contours))
        polygon = np.zeros(labels.shape, np.uint8)
        cv2.fillPoly(polygon, [hull], 1)
        polygon = polygon.astype(bool)
        if stages is not None:
            stages["table"] = polygon
        out = labels.copy()
        rows, cols = labels.shape
        for k, box in enumerate(ndimage.find_objects(labels), start=1):  # each label on its bounding box
            if box is None:
                continue
            mask = labels[box] == k
            h = height[box][mask]
            foot = points[box][mask] - h[:, None] * plane[:3]  # dropped onto the table plane
            foot = foot[np.isfinite(foot).all(axis=1) & (foot[:, 2] > 0)]
            u = np.round(foot[:, 0] * K[0, 0] / foot[:, 2] + K[0, 2]).astype(int)
            v = np.round(foot[:, 1] * K[1, 1] / foot[:, 2] + K[1, 2]).astype(int)
            seen = (u >= 0) & (u < cols) & (v >= 0) & (v < rows)
            inside = polygon[v[seen], u[seen]].sum() / max(len(foot), 1)
            drop = inside < self.min_on_table
            ys, xs = box
            at_border = (ys.start == 0 and mask[0].any()) or (ys.stop == rows and mask[-1].any()) or \
                (xs.start == 0 and mask[:, 0].any()) or (xs.stop == cols and mask[:, -1].any())
            if not drop and at_border:  # at the border: must stand on the table
                hh = h[np.isfinite(h)]
                drop = not hh.size or np.quantile(hh, self.contact_quantile) > self.contact_height
            if not drop and self.crossing_height > 0 and inside < 1 - self.crossing_share:
                # across the table's outline: what overhangs the edge rests on the table, an arm that
                # comes in over the edge does not
                hh = h[np.isfinite(h)]
                drop = not hh.size or np.quantile(hh, self.support_quantile) > self.crossing_height
            if not drop and self.support_height > 0:  # hanging over free table: not an object (a gripper, an arm)
                hh = h[np.isfinite(h)]
                low = float(np.quantile(hh, self.support_quantile)) if hh.size else np.inf
                if low > self.support_height and self.sides_visible(foot, plane):
                    drop = self.over_free_table(labels, k, height)
            if drop:
                out[box][mask] = 0
        return out

    def sides_visible(self, foot: np.ndarray, plane: np.ndarray) -> bool:
        """Whether the camera would see this part's sides if it stood on the table: its footprint's
        farthest point from the camera's nadir is seen support_view_deg or more from straight down.
        Nearer the nadir a standing box shows only its top (its sides are too steep for a depth
        sensor), whose lowest point is its height, so there the support rule cannot tell it from a
        part hanging over the table, and does not judge."""
        if not len(foot):
            return True
        camera = float(plane[3])  # the camera's height above the table (the plane's normal points to it)
        r = float(np.linalg.norm(foot + camera * plane[:3], axis=1).max())  # from the nadir, -camera * normal
        return np.degrees(np.arctan2(r, camera)) >= self.support_view_deg

    def over_free_table(self, labels: np.ndarray, k: int, height: np.ndarray, ring: int = 6) -> bool:
        """Whether the ring of `ring` px around object k is mostly table (`support_free` of its
        readings below min_height): nothing there it could rest on or be hidden behind."""
        mask = labels == k
        y0, y1, x0, x1 = box_of(mask, ring + 1)
        sub = mask[y0:y1, x0:x1]
        around = cv2.dilate(sub.astype(np.uint8), disk(ring)).astype(bool) & ~sub
        h = height[y0:y1, x0:x1][around]
        h = h[np.isfinite(h)]
        return bool(h.size) and float(np.mean(h < self.min_height)) >= self.support_free
