"""A learned class-agnostic instance segmenter's two ends, shared by training and inference
(the net itself is models/instance_seg.py): what the net sees and how its maps become objects.

Input (`encode`): an RGB-D capture at 1/`stride` resolution, channels
  0. height above the table plane (RANSAC, as the rule pipeline fits it) / 0.1 m, clipped to [-2, 5];
  1. depth minus the capture's median depth, / 0.2 m, clipped to [-3, 3];
  2. the share of valid depth readings in the cell;
  3-5. (inputs="rgbd") RGB / 255 - 0.5.
Depth holes take the nearest reading before either depth channel is computed.

Output: 4 maps at the input resolution (Panoptic-DeepLab's heads, Cheng et al., CVPR 2020):
foreground logit, object-centre heatmap (a Gaussian at each object's mask centroid) and the
offset (dx, dy) from each pixel to its object's centre, in units of `OFFSET_SCALE` input
pixels. `decode` keeps the heatmap's local maxima as centres and gives every foreground pixel
of the full-resolution image to the centre its vote (pixel + offset) lands nearest.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import cv2
import numpy as np
from scipy import ndimage

from perception.errors import GraspkitError
from perception.segmentation import Segmentation, _components_of_labels, fill_depth

INPUTS = {"depth": 3, "rgbd": 6}
OFFSET_SCALE = 32.0  # offsets are predicted in units of this many input pixels
CENTRE_SIGMA = 4.0  # px at the net's resolution: the heatmap target's Gaussian
PAD = 16  # the net's total stride: inputs are padded to a multiple of it


def _check(rgb: np.ndarray | None, depth: np.ndarray, K: np.ndarray) -> None:
    if depth is None or K is None:
        raise GraspkitError("segmentation variant 'learned' needs a depth image and intrinsics (an RGB-D .npz capture)")
    if depth.ndim != 2:
        raise GraspkitError(f"depth must be an HxW image, not shape {depth.shape}")
    if rgb is not None and rgb.shape[:2] != depth.shape:
        raise GraspkitError(f"RGB is {rgb.shape[:2]} but depth is {depth.shape}")
    if not np.isfinite(depth).any():
        raise GraspkitError("depth has no valid reading (all NaN)")


def table_height(depth: np.ndarray, K: np.ndarray, stride: int = 4, seed: int = 0, nearest_plane: float = 0.3) -> np.ndarray:
    """Per-pixel height above the table plane (m), NaN where depth is NaN: the rule pipeline's
    plane choice (perception.table_rules; RANSAC on every `stride`-th pixel, and the nearest large
    parallel plane rather than the floor around a small table)."""
    from perception.geometry import backproject
    from perception.table_rules import TableRules, heights

    points = backproject(depth, K)
    if np.isfinite(points[::stride, ::stride, 2]).sum() < 3:
        raise GraspkitError("too few depth readings to fit the table plane")
    rules = TableRules(plane_distance=0.008, ransac_iterations=300, ransac_stride=stride, seed=seed, nearest_plane=nearest_plane)
    return heights(points, rules.table(points))


def encode(rgb: np.ndarray | None, depth: np.ndarray, K: np.ndarray, inputs: str = "rgbd", stride: int = 2) -> np.ndarray:
    """(C, H / stride, W / stride) float32 net input of one capture (see the module doc)."""
    _check(rgb, depth, K)
    if inputs not in INPUTS:
        raise GraspkitError(f"segmenter inputs must be one of {sorted(INPUTS)}, not {inputs!r}")
    valid = np.isfinite(depth)
    filled = fill_depth(depth.astype(np.float32), None)
    height = table_height(filled, K)
    h, w = depth.shape
    size = (w // stride, h // stride)

    def small(a):
        return cv2.resize(np.ascontiguousarray(a, np.float32), size, interpolation=cv2.INTER_AREA)

    chans = [np.clip(small(np.nan_to_num(height)) / 0.1, -2, 5),
             np.clip((small(filled) - float(np.median(filled))) / 0.2, -3, 3),
             small(valid.astype(np.float32))]
    if inputs == "rgbd":
        if rgb is None:
            raise GraspkitError("segmenter inputs 'rgbd' need an RGB image")
        colour = cv2.resize(np.ascontiguousarray(rgb[..., :3]), size, interpolation=cv2.INTER_AREA)
        chans += list(np.moveaxis(colour.astype(np.float32) / 255 - 0.5, -1, 0))
    return np.stack(chans).astype(np.float32)


def pad_to(x: np.ndarray, multiple: int = PAD) -> np.ndarray:
    """(..., H, W) zero-padded at the bottom and right to multiples of `multiple`."""
    h, w = x.shape[-2:]
    ph, pw = (-h) % multiple, (-w) % multiple
    return np.pad(x, [(0, 0)] * (x.ndim - 2) + [(0, ph), (0, pw)]) if ph or pw else x


def targets(labels: np.ndarray, stride: int = 2) -> np.ndarray:
    """(4, H / stride, W / stride) float32 training targets of an instance label image (0 = not
    an object): foreground, centre heatmap, and the offsets (dx, dy) / OFFSET_SCALE to the
    object's centroid (0 off objects)."""
    small = cv2.resize(labels.astype(np.int32).astype(np.float32), (labels.shape[1] // stride, labels.shape[0] // stride),
                       interpolation=cv2.INTER_NEAREST).astype(np.int32)
    h, w = small.shape
    ys, xs = np.mgrid[0:h, 0:w].astype(np.float32)
    out = np.zeros((4, h, w), np.float32)
    out[0] = small > 0
    ids = [int(k) for k in np.unique(small) if k > 0]
    if ids:
        centres = np.array(ndimage.center_of_mass(np.ones_like(small), small, ids), np.float32)  # (n, 2) row, col
        for k, (cy, cx) in zip(ids, centres):
            out[1] = np.maximum(out[1], np.exp(-((xs - cx) ** 2 + (ys - cy) ** 2) / (2 * CENTRE_SIGMA ** 2)))
            m = small == k
            out[2][m] = (cx - xs[m]) / OFFSET_SCALE
            out[3][m] = (cy - ys[m]) / OFFSET_SCALE
    return out


@dataclass
class Decode:
    foreground: float = 0.5  # foreground probability threshold
    centre: float = 0.1  # heatmap peak threshold
    nms_px: int = 7  # a peak is the maximum of its nms_px x nms_px window (net pixels)
    max_objects: int = 20
    min_area: int = 300  # px at full resolution


def decode(maps: np.ndarray, shape: tuple[int, int], stride: int, cfg: Decode) -> np.ndarray:
    """(4, h, w) net maps -> an HxW label image (0 = not an object) of the full-resolution capture."""
    H, W = shape
    h, w = H // stride, W // stride
    maps = maps[:, :h, :w]
    fg = cv2.resize(1 / (1 + np.exp(-maps[0])), (W, H), interpolation=cv2.INTER_LINEAR) > cfg.foreground
    heat = maps[1]
    peaks = (heat == ndimage.maximum_filter(heat, size=cfg.nms_px)) & (heat > cfg.centre)
    groups, count = ndimage.label(peaks, np.ones((3, 3)))  # tied neighbouring maxima are one peak
    at = np.array(ndimage.maximum_position(heat, groups, range(1, count + 1)), int).reshape(-1, 2)
    py, px = at[:, 0], at[:, 1]
    order = np.argsort(-heat[py, px])[: cfg.max_objects]
    labels = np.zeros((H, W), np.int32)
    if not fg.any():
        return labels
    if not len(order):  # no centre: one object per connected foreground part
        return cv2.connectedComponents(fg.astype(np.uint8), connectivity=8)[1].astype(np.int32)
    centres = np.stack([(px[order] + 0.5) * stride - 0.5, (py[order] + 0.5) * stride - 0.5], axis=1)  # full-res x, y
    vy, vx = np.nonzero(fg)
    dx = cv2.resize(np.ascontiguousarray(maps[2]), (W, H), interpolation=cv2.INTER_LINEAR)[vy, vx]
    dy = cv2.resize(np.ascontiguousarray(maps[3]), (W, H), interpolation=cv2.INTER_LINEAR)[vy, vx]
    votes = np.stack([vx + dx * OFFSET_SCALE * stride, vy + dy * OFFSET_SCALE * stride], axis=1).astype(np.float32)
    d2 = ((votes[:, None, :] - centres[None].astype(np.float32)) ** 2).sum(-1)
    labels[vy, vx] = 1 + np.argmin(d2, axis=1)
    return labels


@dataclass
class LearnedSegmenter:
    """The learned variant of the scene task's segmentation: `run` maps a (1, C, h, w) float32
    input to (1, 4, h, w) maps (an ONNX Runtime session, or the Lightning module in-process)."""

    run: Callable[[np.ndarray], np.ndarray]
    inputs: str = "rgbd"
    stride: int = 2
    decode: Decode = None
    region: Callable | None = None  # (labels, depth, K) -> labels: a workspace filter

    def __post_init__(self):
        self.decode = self.decode if isinstance(self.decode, Decode) else Decode(**(self.decode or {}))

    def maps(self, rgb, depth, K) -> np.ndarray:
        x = encode(rgb, depth, K, self.inputs, self.stride)
        return np.asarray(self.run(pad_to(x)[None]))[0]

    def __call__(self, rgb: np.ndarray, depth: np.ndarray | None = None, K: np.ndarray | None = None) -> Segmentation:
        maps = self.maps(rgb, depth, K)
        labels = decode(maps, depth.shape, self.stride, self.decode)
        if self.region is not None:  # the rule pipeline's workspace tests (DepthSegmenter.restrict)
            labels = self.region(labels, depth, K)
        return Segmentation(_components_of_labels(labels, self.decode.min_area, self.decode.max_objects))
