"""Object segmentation on a plain table: the paper's edge-based pipeline (Sec. II-A), and a
depth-based variant for textured tables when a depth image is available.

Faithful pipeline (every parameter is a field):
  1. Sobel gradient magnitude of the gray image; binary edges above an automatic threshold
     (MATLAB `edge(I,'sobel')`: sqrt(4 * mean(|grad|^2)), times `fudge` as in MATLAB's
     cell-detection example that the paper follows).
  2. Dilation with a vertical and a horizontal line structuring element (`line_length` px).
  3. Hole filling.
  4. Morphological opening with a disk (`disk_radius` px).
  5. 8-connected components; components smaller than the area threshold are noise.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np
from scipy import ndimage
from skimage.segmentation import clear_border

from perception.errors import GraspkitError
from perception.part_merging import merge_continuous, merge_convex, merge_enclosed  # noqa: F401 (re-exported)
from perception.stages import Stages
from perception.table_rules import TableRules, box_of as _box, disk as _disk, heights  # noqa: F401 (heights re-exported)


@dataclass
class Instance:
    mask: np.ndarray  # HxW bool
    bbox: tuple[int, int, int, int]  # x, y, width, height (pixels)
    area: int


@dataclass
class Segmentation:
    instances: list[Instance]
    stages: dict[str, np.ndarray] = field(default_factory=dict)  # intermediate binary images (paper Fig. 1)
    timings: dict[str, float] = field(default_factory=dict)  # ms per stage (the scene benchmark's profile)


def _components(binary: np.ndarray, min_area: float, max_objects: int) -> list[Instance]:
    count, labels, stats, _ = cv2.connectedComponentsWithStats(binary.astype(np.uint8), connectivity=8)
    keep = [i for i in range(1, count) if stats[i, cv2.CC_STAT_AREA] >= min_area]
    keep.sort(key=lambda i: -stats[i, cv2.CC_STAT_AREA])
    out = []
    for i in keep[:max_objects]:
        x, y, w, h, a = (int(v) for v in stats[i])
        out.append(Instance(labels == i, (x, y, w, h), a))
    # Reading order (top-to-bottom, left-to-right by centroid row band) so labels 1..N are stable.
    out.sort(key=lambda inst: (inst.bbox[1] + inst.bbox[3] / 2, inst.bbox[0]))
    return out


def _line(length: int, vertical: bool) -> np.ndarray:
    return np.ones((length, 1) if vertical else (1, length), np.uint8)


@dataclass
class EdgeSegmenter:
    """The paper's segmentation. `blur_sigma` > 0 smooths before the gradient (not in the paper;
    0 = faithful); `clear_border` drops components touching the image border (MATLAB example's
    imclearborder, not in the paper)."""

    fudge: float = 0.5
    line_length: int = 3
    disk_radius: int = 2
    min_area: int = 100
    min_area_fraction: float = 0.002
    max_objects: int = 50
    blur_sigma: float = 0.0
    clear_border: bool = False
    keep_stages: bool = False

    def edges(self, gray: np.ndarray) -> np.ndarray:
        g = gray.astype(np.float32) / 255.0
        if self.blur_sigma > 0:
            g = cv2.GaussianBlur(g, (0, 0), self.blur_sigma)
        # MATLAB's Sobel kernels are scaled by 1/8; the threshold is relative, so this only
        # matters for reading the stages.
        gx = cv2.Sobel(g, cv2.CV_32F, 1, 0, ksize=3, scale=1 / 8)
        gy = cv2.Sobel(g, cv2.CV_32F, 0, 1, ksize=3, scale=1 / 8)
        mag2 = gx * gx + gy * gy
        threshold = self.fudge * np.sqrt(4.0 * float(mag2.mean()))
        return np.sqrt(mag2) > threshold

    def __call__(self, rgb: np.ndarray, depth: np.ndarray | None = None, K: np.ndarray | None = None) -> Segmentation:
        gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
        stages = {}
        edges = self.edges(gray)
        dilated = cv2.dilate(cv2.dilate(edges.astype(np.uint8), _line(self.line_length, True)),
                             _line(self.line_length, False))
        filled = ndimage.binary_fill_holes(dilated).astype(np.uint8)
        if self.clear_border:
            filled = clear_border(filled > 0).astype(np.uint8)
        opened = cv2.morphologyEx(filled, cv2.MORPH_OPEN, _disk(self.disk_radius))
        if self.keep_stages:
            stages = {"edges": edges, "dilated": dilated > 0, "filled": filled > 0, "opened": opened > 0}
        min_area = max(self.min_area, self.min_area_fraction * gray.size)
        return Segmentation(_components(opened > 0, min_area, self.max_objects), stages)


@dataclass
class DepthSegmenter(TableRules):
    """Beyond the paper, for textured tables (wood grain defeats any edge threshold): fit the
    table plane to the depth image by RANSAC, keep pixels between `min_height` and `max_height`
    above it, open with a disk and take connected components. Needs a depth image and K.

    For cluttered tables (off by default, so the plain variant stays as it was):
    - `fill_holes`: depth holes up to this many pixels from a reading take the nearest reading,
      then a 5 px median, before the plane test (sensor dropouts otherwise speckle every mask);
    - `workspace`: the table is the plane's largest connected inlier region and its convex hull;
      an object's footprint (its points dropped onto the plane, projected into the image) must
      lie `min_on_table` inside that polygon, so tall objects at the far edge stay and what
      stands beyond the edge goes; an object that touches the image border must stand on the
      table (its lowest `contact_quantile` within `contact_height`), and with `support_height`
      every object must (grippers and arms hanging over the table are not objects); `roi` (a camera-frame box
      [[x0, y0, z0], [x1, y1, z1]] in metres) or `roi_mask` (a boolean image) restricts it further;
    - `split: watershed`: touching objects are cut apart by a watershed of the mask on an
      elevation map of depth steps, surface-normal creases and colour (Sobel) edges, seeded by
      the mask's parts away from those boundaries.

    The table rules and their settings are `perception.table_rules.TableRules`."""

    disk_radius: int = 3
    close_radius: int = 9  # closes rings such as a bowl's rim around its low inner bottom
    min_area: int = 400
    min_area_fraction: float = 0.002
    max_objects: int = 20
    keep_stages: bool = False
    fill_holes: int = 0  # px (0 = off)
    split: str = "none"  # none | watershed
    depth_step: float = 0.01  # m between neighbouring pixels: a boundary between objects
    crease_deg: float = 40.0  # normal change across 2 px: a boundary
    colour_weight: float = 1.0  # weight of colour edges in the elevation map
    seed_erosion: int = 4  # px: seeds are the mask's parts this far from every boundary
    grow: int = 0  # px: objects grow this far into pixels higher than grow_height (0 = off)
    grow_height: float = 0.004  # m
    convex: float = 0.0  # parts meeting at a convex edge this sharp ((n1 - n2) . d, LCCP) join (0 = off)
    continuous: float = 0.0  # m: parts whose shared boundary has a median depth step below this join (0 = off)
    enclosed: float = 0.0  # a part with this share of its outline on one other part joins it (0 = off)

    def __post_init__(self):
        super().__post_init__()
        if self.split not in ("none", "watershed"):
            raise GraspkitError(f"segmentation split must be none or watershed, not {self.split!r}")

    def __call__(self, rgb: np.ndarray, depth: np.ndarray | None = None, K: np.ndarray | None = None) -> Segmentation:
        if depth is None or K is None:
            raise GraspkitError("segmentation variant 'depth' needs a depth image and intrinsics (an RGB-D .npz capture)")
        from perception.geometry import backproject

        t = Stages()
        with t("hole filling"):
            if self.fill_holes:
                depth = fill_depth(depth, self.fill_holes)
        with t("plane fit"):
            points = backproject(depth, K)  # HxWx3, NaN where no reading
            plane = self.table(points)
            height = heights(points, plane)
        with t("object mask"):
            with np.errstate(invalid="ignore"):
                above = (height > self.min_height) & (height < self.max_height)
            opened = cv2.morphologyEx(above.astype(np.uint8), cv2.MORPH_OPEN, _disk(self.disk_radius))
            closed = cv2.morphologyEx(opened, cv2.MORPH_CLOSE, _disk(self.close_radius)) if self.close_radius else opened
            filled = fill_holes(closed)
        stages = {"above_plane": above, "opened": filled} if self.keep_stages else {}
        min_area = max(self.min_area, self.min_area_fraction * depth.size)
        if self.split == "watershed":
            labels = self._split(filled, points, rgb, stages, K, t)
        else:
            with t("connected components"):
                labels = cv2.connectedComponents(filled.astype(np.uint8), connectivity=8)[1]
        if self.grow:  # the object's lowest band, below min_height, back to each object
            with t("grow"):
                if labels.any():  # on the labels' box plus the growth: the same labels, faster
                    y0, y1, x0, x1 = _box(labels > 0, self.grow + 1)
                    sub = labels[y0:y1, x0:x1]
                    with np.errstate(invalid="ignore"):
                        low = height[y0:y1, x0:x1] > self.grow_height
                    labels = labels.copy()
                    labels[y0:y1, x0:x1] = np.where((sub == 0) & low, expand_labels(sub, self.grow), sub)
        if self.workspace:
            with t("table tests"):
                labels = self.on_table(labels, points, height, plane, K, stages if self.keep_stages else None)
        if self.roi is not None or self.roi_mask is not None:
            with t("workspace box"):
                labels = self.in_roi(labels, points)
        with t("instances"):
            instances = _components_of_labels(labels, min_area, self.max_objects)
        return Segmentation(instances, stages, t.ms)

    def restrict(self, labels: np.ndarray, depth: np.ndarray, K: np.ndarray) -> np.ndarray:
        """Another segmenter's label image through this one's workspace rules (the table
        footprint and border tests, then the roi), on its own plane fit of `depth`."""
        from perception.geometry import backproject

        filled = fill_depth(depth, self.fill_holes) if self.fill_holes else depth
        points = backproject(filled, K)
        plane = self.table(points)
        height = heights(points, plane)
        if self.workspace:
            labels = self.on_table(labels, points, height, plane, K)
        if self.roi is not None or self.roi_mask is not None:
            labels = self.in_roi(labels, points)
        return labels

    def _split(self, mask: np.ndarray, points: np.ndarray, rgb: np.ndarray, stages: dict, K: np.ndarray,
               t: Stages) -> np.ndarray:
        from skimage.segmentation import watershed

        out = np.zeros(mask.shape, np.int32)
        z = points[..., 2]
        if not mask.any() or not np.isfinite(z).any():
            return out
        with t("elevation map"):
            # Everything below runs on the mask's bounding box plus a margin wider than every
            # filter's reach (smoothing 6 px, gradients 1, creases 2): the same labels as on the
            # whole image, in a fraction of the time when the objects cover a small part of it.
            y0, y1, x0, x1 = _box(mask, SPLIT_MARGIN)
            if self.fill_holes and np.isfinite(z).all():
                zs = z.astype(np.float32)
            else:  # every hole filled from its nearest reading, on a wider box (the fill reaches in)
                b0, b1, a0, a1 = _box(mask, 3 * SPLIT_MARGIN)
                zs = np.zeros(z.shape, np.float32)
                zs[b0:b1, a0:a1] = fill_depth(z[b0:b1, a0:a1], None)
            K = np.array(K, float)
            K[0, 2] -= x0
            K[1, 2] -= y0
            mask = mask[y0:y1, x0:x1]
            elevation, p, n = self._elevation(mask, zs[y0:y1, x0:x1], rgb[y0:y1, x0:x1], K)
        with t("watershed"):
            boundary = (elevation >= 1.0) & mask
            seeds = cv2.erode((mask & ~boundary).astype(np.uint8), _disk(self.seed_erosion))
            markers = cv2.connectedComponents(seeds, connectivity=4)[1]
            if self.keep_stages:
                stages["boundaries"] = boundary
            labels = watershed(elevation, markers, mask=mask)
            # a part of the mask with no seed (small, or all boundary) stays one object
            rest = cv2.connectedComponents((mask & (labels == 0)).astype(np.uint8), connectivity=8)[1]
            labels[rest > 0] = rest[rest > 0] + labels.max()
        with t("merge rules"):
            if self.continuous > 0 and labels.max() > 1:
                labels = merge_continuous(labels, zs[y0:y1, x0:x1], self.continuous)
            if self.convex > 0 and labels.max() > 1:
                n *= -np.sign((n * p).sum(-1, keepdims=True) + 1e-12)  # normals toward the camera
                labels = merge_convex(labels, p, n, self.convex)
            if self.enclosed > 0 and labels.max() > 1:
                labels = merge_enclosed(labels, self.enclosed)
        out[y0:y1, x0:x1] = labels
        return out

    def _elevation(self, mask: np.ndarray, zs: np.ndarray, rgb: np.ndarray, K: np.ndarray):
        """The watershed's elevation map (depth steps, normal creases, colour edges; 1 = a
        boundary) of the hole-filled depth `zs`, with the smoothed points and normals the merge
        rules use."""
        # depth steps across 2 px, in units of depth_step
        step = np.zeros_like(zs)
        step[:, 1:-1] = np.abs(zs[:, 2:] - zs[:, :-2])
        step[1:-1, :] = np.maximum(step[1:-1, :], np.abs(zs[2:, :] - zs[:-2, :]))
        step /= self.depth_step
        # normal creases: normals of the smoothed surface, the angle between normals 4 px apart
        h, w = zs.shape
        u, v = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
        fx, fy, cx, cy = (np.float32(K[0, 0]), np.float32(K[1, 1]), np.float32(K[0, 2]), np.float32(K[1, 2]))
        p = np.stack([(u - cx) * zs / fx, (v - cy) * zs / fy, zs], axis=-1)  # float32: half the time of float64
        p = cv2.GaussianBlur(p, (0, 0), 1.5)
        # np.gradient, np.cross, the norm and the dot products written out on one channel at a
        # time: the same arithmetic in the same order (the same bits), a third of the time
        gx, gy = [_gradient(p[..., c], 1) for c in range(3)], [_gradient(p[..., c], 0) for c in range(3)]
        n = [gx[1] * gy[2] - gx[2] * gy[1], gx[2] * gy[0] - gx[0] * gy[2], gx[0] * gy[1] - gx[1] * gy[0]]
        norm = np.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) + 1e-12
        n = [c / norm for c in n]
        crease = np.zeros(mask.shape, np.float32)
        cos_x = n[0][:, 4:] * n[0][:, :-4] + n[1][:, 4:] * n[1][:, :-4] + n[2][:, 4:] * n[2][:, :-4]
        cos_y = n[0][4:] * n[0][:-4] + n[1][4:] * n[1][:-4] + n[2][4:] * n[2][:-4]
        n = np.stack(n, axis=-1)
        crease[:, 2:-2] = np.degrees(np.arccos(np.clip(cos_x, -1, 1)))
        crease[2:-2, :] = np.maximum(crease[2:-2, :], np.degrees(np.arccos(np.clip(cos_y, -1, 1))))
        crease /= self.crease_deg
        smooth = cv2.GaussianBlur(rgb.astype(np.float32) / 255, (0, 0), 1.0)
        grads = [cv2.Sobel(np.ascontiguousarray(smooth[..., c]), cv2.CV_32F, dx, dy, ksize=3)
                 for c in range(3) for dx, dy in ((1, 0), (0, 1))]
        colour = np.sqrt(sum(g * g for g in grads)) * self.colour_weight
        elevation = np.maximum.reduce([step, crease, colour])
        return elevation, p, n


def _gradient(f: np.ndarray, axis: int) -> np.ndarray:
    """np.gradient(f, axis=axis) of a 2-D array: central differences inside, one-sided at the edges."""
    f = np.moveaxis(f, axis, 0)
    out = np.empty(f.shape, f.dtype)
    out[1:-1] = (f[2:] - f[:-2]) / 2.0
    out[0] = f[1] - f[0]
    out[-1] = f[-1] - f[-2]
    return np.moveaxis(out, 0, axis)


SPLIT_MARGIN = 16  # px around the objects' mask: more than the elevation map's filters reach


def fill_depth(depth: np.ndarray, radius: int | None) -> np.ndarray:
    """Holes (NaN) up to `radius` px from a reading (None = all) take the nearest reading; then a
    5 px median against the sensor's per-pixel noise. Farther holes stay NaN."""
    holes = ~np.isfinite(depth)
    if not holes.any():
        return cv2.medianBlur(depth.astype(np.float32), 5)
    if holes.all():
        return depth.astype(np.float32)
    filled = cv2.medianBlur(depth.ravel()[_nearest(holes)].astype(np.float32), 5)
    if radius is not None:
        filled[_farther_than(holes, radius)] = np.nan
    return filled


def _nearest(missing: np.ndarray) -> np.ndarray:
    """Flat index of each pixel's nearest pixel that is not `missing`, by OpenCV's labelled
    distance transform (5x5 mask; label k is the k-th such pixel in raster order): 4 ms on a
    640x480 image against scipy's exact EDT with indices, 39 ms. Where two pixels are almost
    equally near it may pick the other (measured on the clutter table: docs/experiments/scene.md)."""
    labels = cv2.distanceTransformWithLabels(missing.astype(np.uint8), cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL)[1]
    return np.flatnonzero(~missing.ravel())[labels.ravel() - 1].reshape(missing.shape)


def _farther_than(missing: np.ndarray, radius: float) -> np.ndarray:
    """The `missing` pixels whose Euclidean distance to the nearest other pixel exceeds
    `radius` px: those the other pixels' dilation by the disk of offsets dy² + dx² <= radius²
    does not reach. The same pixels as thresholding the exact distance transform, in a tenth
    of its time at the few-pixel radii used here."""
    r = int(np.floor(radius))
    dy, dx = np.mgrid[-r:r + 1, -r:r + 1]
    disk = ((dy * dy + dx * dx) <= radius * radius).astype(np.uint8)
    return missing & (cv2.dilate((~missing).astype(np.uint8), disk) == 0)


def expand_labels(labels: np.ndarray, distance: float) -> np.ndarray:
    """skimage.segmentation.expand_labels: background pixels within `distance` px of a label
    take the nearest one, through _nearest (a sixth of the time)."""
    background = labels == 0
    if background.all() or not background.any():
        return labels.copy()
    out = labels.ravel()[_nearest(background)]
    out[_farther_than(background, distance)] = 0
    return out


def fill_holes(binary: np.ndarray) -> np.ndarray:
    """scipy's binary_fill_holes (background 4-connected to the border stays, the rest is
    filled) by one flood fill from the border: the same mask in a fifth of the time."""
    pad = np.zeros((binary.shape[0] + 2, binary.shape[1] + 2), np.uint8)
    pad[1:-1, 1:-1] = binary != 0
    cv2.floodFill(pad, None, (0, 0), 2, flags=4)
    return pad[1:-1, 1:-1] != 2


def _components_of_labels(labels: np.ndarray, min_area: float, max_objects: int) -> list[Instance]:
    """Instances of a label image (0 = background), largest first up to max_objects, in
    reading order; each label's largest connected part (found in the label's bounding box)."""
    out = []
    for k, box in enumerate(ndimage.find_objects(labels), start=1):
        if box is None:
            continue
        for inst in _components(labels[box] == k, min_area, 1):
            mask = np.zeros(labels.shape, bool)
            mask[box] = inst.mask
            x, y, w, h = inst.bbox
            out.append(Instance(mask, (x + box[1].start, y + box[0].start, w, h), inst.area))
    out.sort(key=lambda inst: -inst.area)
    out = out[:max_objects]
    out.sort(key=lambda inst: (inst.bbox[1] + inst.bbox[3] / 2, inst.bbox[0]))
    return out


def crop(rgb: np.ndarray, inst: Instance, margin: float = 0.1, mask_background: bool = False) -> np.ndarray:
    """The object's bounding box plus a relative margin (optionally with the background
    whitened), the input the classifiers see."""
    x, y, w, h = inst.bbox
    mx, my = int(round(margin * w)), int(round(margin * h))
    x0, y0 = max(0, x - mx), max(0, y - my)
    x1, y1 = min(rgb.shape[1], x + w + mx), min(rgb.shape[0], y + h + my)
    out = rgb[y0:y1, x0:x1].copy()
    if mask_background:
        out[~inst.mask[y0:y1, x0:x1]] = 255
    return out
