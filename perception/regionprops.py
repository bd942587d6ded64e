"""Region properties of a binary object mask, with MATLAB regionprops / scikit-image definitions
(paper Sec. II-D), computed from image moments with NumPy.

Conventions:
- Pixel coordinates: x = column (right), y = row (down); centroid is (x, y).
- `orientation_deg`: MATLAB's Orientation, the angle in degrees between the image x-axis and
  the major axis of the ellipse with the same second moments, in (-90, 90], counter-clockwise
  as seen on screen (so a major axis rising to the right is positive, although image y grows
  downwards). scikit-image's `orientation` is measured from the row axis in radians:
  orientation_deg = wrap(degrees(skimage orientation) - 90).
- `major_axis`/`minor_axis`: lengths of that ellipse's axes (skimage's axis_major_length,
  axis_minor_length; 4 sqrt(eigenvalue) of the normalised central second moments).
- `max_length`/`min_length` (the paper's Maximum/Minimum Length): the object's extent in pixels
  along the major axis and across it (measured on pixel centres, + 1 pixel).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from graspkit.errors import GraspkitError


@dataclass
class RegionProps:
    label: int
    area: int
    centroid: tuple[float, float]  # (x, y)
    orientation_deg: float
    major_axis: float
    minor_axis: float
    max_length: float
    min_length: float
    bbox: tuple[int, int, int, int]  # x, y, width, height

    def to_dict(self) -> dict:
        return asdict(self)


def _wrap_half_turn(deg: float) -> float:
    """Into (-90, 90]."""
    deg = (deg + 90.0) % 180.0 - 90.0
    return 90.0 if deg == -90.0 else deg


def region_props(mask: np.ndarray, label: int = 1) -> RegionProps:
    mask = np.asarray(mask, dtype=bool)
    if mask.ndim != 2:
        raise GraspkitError(f"a region mask must be 2-D, got shape {mask.shape}")
    rows, cols = np.nonzero(mask)
    area = int(rows.size)
    if area == 0:
        raise GraspkitError("region mask is empty")
    r0, c0 = rows.mean(), cols.mean()
    dr, dc = rows - r0, cols - c0
    # Normalised central second moments of the pixel centres (scikit-image's definition;
    # MATLAB adds 1/12, the second moment of a unit pixel, to mu_rr and mu_cc, so its axis
    # lengths are larger by a fraction of a pixel).
    mu_rr = (dr * dr).mean()
    mu_cc = (dc * dc).mean()
    mu_rc = (dr * dc).mean()
    common = np.sqrt((mu_rr - mu_cc) ** 2 + 4.0 * mu_rc ** 2)
    lam1, lam2 = (mu_rr + mu_cc + common) / 2.0, (mu_rr + mu_cc - common) / 2.0
    major, minor = 4.0 * np.sqrt(lam1), 4.0 * np.sqrt(max(lam2, 0.0))
    # Angle of the major axis from the x-axis, counter-clockwise on screen (y up = -row).
    # (-mu_rc) because screen y = -row.
    theta = 0.5 * np.degrees(np.arctan2(-2.0 * mu_rc, mu_cc - mu_rr))
    theta = _wrap_half_turn(float(theta))
    t = np.radians(theta)
    axis = np.array([np.cos(t), -np.sin(t)])  # (dx, drow): major axis direction in image coords
    along = dc * axis[0] + dr * axis[1]
    across = -dc * axis[1] + dr * axis[0]
    x, y = int(cols.min()), int(rows.min())
    return RegionProps(
        label=label, area=area, centroid=(float(c0), float(r0)), orientation_deg=theta,
        major_axis=float(major), minor_axis=float(minor),
        max_length=float(along.max() - along.min() + 1.0), min_length=float(across.max() - across.min() + 1.0),
        bbox=(x, y, int(cols.max()) - x + 1, int(rows.max()) - y + 1),
    )
