"""Region properties of a binary object mask, with MATLAB regionprops / scikit-image definitions
(paper Sec. II-D): scikit-image's `regionprops` does the moments; only MATLAB's orientation
convention and the extents along and across the major axis are converted here.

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
from skimage.measure import regionprops

from perception.errors import GraspkitError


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
    if not mask.any():
        raise GraspkitError("region mask is empty")
    props = regionprops(mask.astype(np.uint8))[0]
    r0, c0 = props.centroid
    # MATLAB's Orientation: from the x-axis, counter-clockwise on screen, in (-90, 90];
    # scikit-image's is from the row axis, in radians.
    theta = _wrap_half_turn(float(np.degrees(props.orientation)) - 90.0)
    t = np.radians(theta)
    rows, cols = props.coords[:, 0] - r0, props.coords[:, 1] - c0
    along = cols * np.cos(t) - rows * np.sin(t)  # screen y is -row
    across = cols * np.sin(t) + rows * np.cos(t)
    min_row, min_col, max_row, max_col = props.bbox
    return RegionProps(
        label=label, area=int(props.area), centroid=(float(c0), float(r0)), orientation_deg=theta,
        major_axis=float(props.axis_major_length), minor_axis=float(props.axis_minor_length),
        max_length=float(along.max() - along.min() + 1.0), min_length=float(across.max() - across.min() + 1.0),
        bbox=(int(min_col), int(min_row), int(max_col - min_col), int(max_row - min_row)),
    )
