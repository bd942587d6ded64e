"""Model-input encodings, defined once and shared by training (the datamodules) and
prediction (the predictors of graspkit.tasks, which run ONNX exports without torch).

NumPy and OpenCV only: importing this module loads no training stack.
"""

from __future__ import annotations

import cv2
import numpy as np


# ----------------------------------------------------------------------------- images
def letterbox(image: np.ndarray, size: int, fill: int = 255) -> np.ndarray:
    """Resize the longer side to `size` and pad the shorter one evenly with `fill` (white, the
    CNN's augmentation fill), so shapes keep their proportions."""
    h, w = image.shape[:2]
    scale = size / max(h, w)
    nh, nw = max(1, round(h * scale)), max(1, round(w * scale))
    small = cv2.resize(image, (nw, nh), interpolation=cv2.INTER_AREA)
    out = np.full((size, size) + image.shape[2:], fill, dtype=image.dtype)
    top, left = (size - nh) // 2, (size - nw) // 2
    out[top:top + nh, left:left + nw] = small
    return out


def encode_rgb(images, size: int, keep_aspect: bool = False) -> np.ndarray:
    """RGB uint8 arrays of any size -> (N, 3, size, size) float32 in [0, 1]. By default the aspect
    ratio is not kept (crops are classified whole, as the paper's classifier sees resized
    images); `keep_aspect` letterboxes instead."""
    if keep_aspect:
        out = np.stack([letterbox(im, size) for im in images])
    else:
        out = np.stack([cv2.resize(im, (size, size), interpolation=cv2.INTER_AREA) for im in images])
    return np.ascontiguousarray(out.transpose(0, 3, 1, 2), dtype=np.float32) / np.float32(255.0)


def depth_channel(depth: np.ndarray) -> np.ndarray:
    """Depth relative to the object's median, in decimetres; 0 where there is no reading."""
    valid = np.isfinite(depth)
    if not valid.any():
        return np.zeros_like(depth, dtype=np.float32)
    return np.where(valid, (depth - np.median(depth[valid])) * 10.0, 0.0).astype(np.float32)


def encode_rgbd(images, size: int) -> np.ndarray:
    """(N, C, size, size) float32: RGB in [0, 1] (+ the depth channel when the inputs carry a
    fourth channel, as `depth_channel` makes it)."""
    rgb = encode_rgb([np.ascontiguousarray(im[..., :3]).astype(np.uint8) for im in images], size)
    if images[0].shape[-1] != 4:
        return rgb
    depth = np.stack([cv2.resize(im[..., 3].astype(np.float32), (size, size), interpolation=cv2.INTER_NEAREST)
                      for im in images])
    return np.concatenate([rgb, depth[:, None]], axis=1)


# ----------------------------------------------------------------------------- text
PAD, UNKNOWN = 0, 1  # token ids of padding and of words outside the vocabulary


def encode_tokens(token_lists, index: dict[str, int], max_len: int) -> np.ndarray:
    """Token lists -> (N, max_len) int64 ids, zero-padded, unknown words UNKNOWN."""
    ids = np.full((len(token_lists), max_len), PAD, dtype=np.int64)
    for i, tokens in enumerate(token_lists):
        row = [index.get(t, UNKNOWN) for t in tokens][:max_len]
        ids[i, : len(row)] = row
    return ids


# ----------------------------------------------------------------------------- point clouds
def sample_points(points: np.ndarray, n: int, rng: np.random.Generator, point_scale: float | None) -> np.ndarray:
    """n points (with replacement when the cloud is smaller), centred on the centroid; scaled
    into the unit sphere (point_scale None: size normalised away, as the paper's images) or
    divided by a fixed `point_scale` in metres (size kept: a cue to the grasp type)."""
    idx = rng.choice(len(points), n, replace=len(points) < n)
    p = points[idx] - points.mean(axis=0)
    p = p / (max(np.linalg.norm(p, axis=1).max(), 1e-6) if point_scale is None else float(point_scale))
    return p.astype(np.float32)


def encode_clouds(clouds, n_points: int, point_scale: float | None, seed: int) -> np.ndarray:
    """(N, n_points, 3) float32: one deterministic sample per cloud (the same seed gives the same
    points in evaluation and in predict)."""
    rng = np.random.default_rng(seed)
    return np.stack([sample_points(c, n_points, rng, point_scale) for c in clouds])


# ----------------------------------------------------------------------------- planar grasps
def grasp_frame(shape: tuple[int, int], image_height: int, crop: int) -> np.ndarray:
    """The 2x3 map from an image's pixels to the grasp nets' input: scale to `image_height`
    rows (the pixel scale the net was trained at), then the central `crop` x `crop` window."""
    h, w = shape[:2]
    s = image_height / h
    return np.array([[s, 0.0, crop / 2 - s * w / 2], [0.0, s, crop / 2 - s * h / 2]])


def warp_input(image: np.ndarray, M: np.ndarray, crop: int) -> np.ndarray:
    """One image (HxWx3 uint8 RGB, or HxWx4 float32: RGB 0-255 + `depth_channel`) through M ->
    (C, crop, crop) float32, RGB in [0, 1]; the border is replicated."""
    out = cv2.warpAffine(np.ascontiguousarray(image).astype(np.float32), M, (crop, crop), flags=cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_REPLICATE)
    out = out.reshape(crop, crop, -1).transpose(2, 0, 1).copy()
    out[:3] /= 255.0
    return out


def encode_grasp_inputs(images, image_height: int, crop: int) -> tuple[np.ndarray, list[np.ndarray]]:
    """(N, C, crop, crop) float32 net inputs and each image's 2x3 map into them."""
    frames = [grasp_frame(im.shape, image_height, crop) for im in images]
    return np.stack([warp_input(im, M, crop) for im, M in zip(images, frames)]), frames
