"""Rules that join the watershed's parts of one object (perception.segmentation.DepthSegmenter's
merge stage): across convex edges (LCCP), where the depth surface runs on, and parts enclosed by
another. Each reads only its parts' boxes (ndimage.find_objects), which gives the same labels as
whole-image masks in a fraction of the time."""

from __future__ import annotations

import cv2
import numpy as np
from scipy import ndimage


def merge_continuous(labels: np.ndarray, depth: np.ndarray, step: float, min_pixels: int = 10) -> np.ndarray:
    """Adjacent parts joined where the depth surface runs on across their shared boundary (the
    median depth difference of its 4-neighbour pixel pairs below `step` m, over at least
    `min_pixels` pairs): a drill's handle and body, a banana cut at a crease, stay one object;
    objects side by side meet at a depth step."""
    keys, diffs = [], []
    for a, b, za, zb in ((labels[:, 1:], labels[:, :-1], depth[:, 1:], depth[:, :-1]),
                         (labels[1:], labels[:-1], depth[1:], depth[:-1])):
        touch = (a != b) & (a > 0) & (b > 0)
        lo, hi = np.minimum(a[touch], b[touch]).astype(np.int64), np.maximum(a[touch], b[touch]).astype(np.int64)
        keys.append(lo * (int(labels.max()) + 1) + hi)
        diffs.append(np.abs(za[touch] - zb[touch]))
    keys, diffs = np.concatenate(keys), np.concatenate(diffs)
    if not keys.size:
        return labels
    order = np.lexsort((diffs, keys))
    keys, diffs = keys[order], diffs[order]
    pairs, start, count = np.unique(keys, return_index=True, return_counts=True)
    median = diffs[start + count // 2]
    parent = {int(k): int(k) for k in np.unique(labels[labels > 0])}

    def root(k):
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    base = int(labels.max()) + 1
    for key, n, m in zip(pairs, count, median):
        if n >= min_pixels and np.isfinite(m) and m < step:
            a, b = divmod(int(key), base)
            parent[root(b)] = root(a)
    lut = np.arange(base)
    for k in parent:
        lut[k] = root(k)
    return lut[labels]


def merge_convex(labels: np.ndarray, points: np.ndarray, normals: np.ndarray, sharpness: float,
                 band: int = 6) -> np.ndarray:
    """Adjacent parts joined across a convex edge, the convexity rule of LCCP (Stein et al.,
    CVPR 2014): near their shared boundary (`band` px), with mean points x1, x2 and mean normals
    n1, n2, the edge is convex when (n1 - n2) . (x1 - x2) / |x1 - x2| > `sharpness`. A box's top
    and side, a can's lid and wall meet at convex edges; two objects side by side meet in a
    concave or flat seam and stay apart."""
    ids = [int(k) for k in np.unique(labels[labels > 0])]
    pairs = set()  # parts that touch (4-neighbours with two different labels)
    for x, y in ((labels[:, 1:], labels[:, :-1]), (labels[1:], labels[:-1])):
        touch = (x != y) & (x > 0) & (y > 0)
        pairs.update((int(min(i, j)), int(max(i, j))) for i, j in set(zip(x[touch].tolist(), y[touch].tolist())))
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * band + 1, 2 * band + 1))
    boxes = ndimage.find_objects(labels)  # each pair is measured in its parts' boxes (the same sums)
    parent = {k: k for k in ids}

    def root(k):
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    for a, b in sorted(pairs):
        w = _window(boxes[a - 1], boxes[b - 1], band + 1, labels.shape)
        sub = labels[w]
        in_a, in_b = sub == a, sub == b
        side_a = in_a & cv2.dilate(in_b.astype(np.uint8), kernel).astype(bool)
        side_b = in_b & cv2.dilate(in_a.astype(np.uint8), kernel).astype(bool)
        if side_a.sum() < 10 or side_b.sum() < 10:
            continue
        pw, nw = points[w], normals[w]
        xa, xb = pw[side_a].mean(0), pw[side_b].mean(0)
        na, nb = nw[side_a].mean(0), nw[side_b].mean(0)
        na, nb = na / (np.linalg.norm(na) + 1e-12), nb / (np.linalg.norm(nb) + 1e-12)
        d = xa - xb
        if np.linalg.norm(d) > 0 and (na - nb) @ d / np.linalg.norm(d) > sharpness:
            parent[root(b)] = root(a)
    lut = np.arange(int(labels.max()) + 1)
    for k in ids:
        lut[k] = root(k)
    return lut[labels].astype(labels.dtype)


def _window(box_a: tuple, box_b: tuple | None, pad: int, shape) -> tuple[slice, slice]:
    """The rows and columns around one or two find_objects boxes, `pad` px wider, in the image."""
    boxes = [b for b in (box_a, box_b) if b is not None]
    y0, y1 = min(b[0].start for b in boxes), max(b[0].stop for b in boxes)
    x0, x1 = min(b[1].start for b in boxes), max(b[1].stop for b in boxes)
    return (slice(max(0, y0 - pad), min(shape[0], y1 + pad)), slice(max(0, x0 - pad), min(shape[1], x1 + pad)))


def merge_enclosed(labels: np.ndarray, share: float) -> np.ndarray:
    """A part whose outline lies on one other part for at least `share` of its length (a cup's
    inside within its rim, a patch inside a clamp's ring) joins that part, smallest parts first.
    Objects that merely touch share a small part of their outlines and stay apart."""
    labels = labels.copy()
    while True:
        ids, sizes = np.unique(labels[labels > 0], return_counts=True)
        boxes = ndimage.find_objects(labels)  # each part's outline is read in its box, 1 px wider
        joined = False
        for k in ids[np.argsort(sizes)]:
            w = _window(boxes[k - 1], None, 1, labels.shape)
            sub = labels[w]
            mask = sub == k
            ring = cv2.dilate(mask.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool) & ~mask
            around = sub[ring]
            if not around.size:
                continue
            counts = np.bincount(around)
            other = int(np.argmax(counts[1:])) + 1 if len(counts) > 1 else 0
            if other and counts[other] >= share * around.size:
                sub[mask] = other
                joined = True
                break
        if not joined:
            return labels
