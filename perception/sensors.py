"""Depth sensor models for rendered captures, beyond the calibrated one (perception/render.py
`_sensor`, measured on rgbd_tabletop's captures):

- `structured_light`, a Kinect v1 / PrimeSense-like projector-camera pair (7.5 cm baseline along the
  image x axis). Depth comes from disparity quantised to 1/8 px. Holes appear where the projector's
  pattern is shadowed: a band beside every near-to-far step, on the far side, as wide as the
  disparity jump.
- `active_stereo`, a RealSense D4xx-like pair (5 cm baseline). Noise grows with z² (subpixel
  disparity error 0.08 px). At depth edges, "flying pixels" take depths between the two surfaces.
  Holes appear where the texture projector leaves no matchable texture (random dropouts, more at a
  grazing view).

Each takes the ray-cast z-depth (metres, NaN = no hit), the focal length in pixels and a NumPy
Generator, and returns the sensed depth (NaN = no reading). The constants are the sensors'
published geometry and typical figures, not measurements of ours.
"""

from __future__ import annotations

import numpy as np

SENSORS = ("calibrated", "structured_light", "active_stereo")


def structured_light(depth: np.ndarray, fx: float, rng=None, baseline: float = 0.075, subpixel: float = 1 / 8,
                     max_range: float = 3.5) -> np.ndarray:
    d = depth.astype(np.float64).copy()
    d[~(d < max_range)] = np.nan
    disparity = fx * baseline / d
    disparity = np.round(disparity / subpixel) * subpixel  # the sensor's disparity steps: its depth noise
    out = fx * baseline / disparity
    # projector shadows: scanning along x (the baseline), a step from near (large disparity) to
    # far leaves the next (disparity jump) pixels unlit on the far side
    h, w = d.shape
    holes = np.zeros(d.shape, bool)
    disp = np.nan_to_num(fx * baseline / d, nan=0.0)
    jump = disp[:, :-1] - disp[:, 1:]  # > 0: near at x, far at x + 1
    rows, cols = np.nonzero(jump > 1.0)
    for r, c in zip(rows, cols):
        holes[r, c + 1:min(c + 1 + int(np.ceil(jump[r, c])), w)] = True
    out[holes] = np.nan
    return out.astype(np.float32)


def active_stereo(depth: np.ndarray, fx: float, rng, baseline: float = 0.05, subpixel: float = 0.08,
                  dropout: float = 0.02, max_range: float = 3.0, edge_step: float = 0.02) -> np.ndarray:
    d = depth.astype(np.float64).copy()
    d[~(d < max_range)] = np.nan
    sigma = d * d * subpixel / (fx * baseline)  # depth error of a subpixel disparity error
    out = d + rng.normal(0, 1, d.shape) * np.nan_to_num(sigma)
    # flying pixels: on a depth step, the pixel on either side takes a blend of the two surfaces
    right = np.roll(d, -1, axis=1)
    edge = np.abs(right - d) > edge_step
    edge[:, -1] = False
    t = rng.uniform(0.2, 0.8, d.shape)
    flying = edge & (rng.random(d.shape) < 0.7)
    out[flying] = (t * d + (1 - t) * right)[flying]
    out[rng.random(d.shape) < dropout] = np.nan
    return out.astype(np.float32)


def sense(depth: np.ndarray, model: str, fx: float, rng, calibrated) -> np.ndarray:
    """Depth through one sensor model; `calibrated(depth, rng)` is the project's measured model."""
    from perception.errors import GraspkitError

    if model == "calibrated":
        return calibrated(depth, rng)
    if model == "structured_light":
        return structured_light(depth, fx, rng)
    if model == "active_stereo":
        return active_stereo(depth, fx, rng)
    raise GraspkitError(f"unknown sensor model '{model}' ({', '.join(SENSORS)})")
