"""UMD-i / UMD part-affordance reader and the task's label rules.

Reads `UMD_i/dataset/<category>_<NN>/<..>_{rgb.jpg,depth.png,label_rank.npy}` from the unzipped
folder or straight from `UMD_i.zip`; the full UMD layout (`tools/<instance>/<instance>_<frame>_
{rgb.jpg,depth.png,label_rank.mat}`) is read the same way (label_rank.mat via scipy.io).

Label rules (written here once; the README repeats them):
- Channels of `label_rank`: grasp, cut, scoop, contain, pound, support, wrap-grasp; 1 is the
  primary region of an affordance, 2 secondary, 3+ lower ranks, 9 object pixels where it does
  not apply, 0 background.
- **Purposes** of an object: the functional affordances (cut, scoop, contain, pound, support,
  wrap-grasp) that have a primary (rank 1) region. A mug is contain + wrap-grasp, a knife cut.
- **Grasp map** of a purpose (where a hand holds the object to serve it): for contain and
  wrap-grasp, the wrap-grasp primary region when the object has one; otherwise (and for every
  tool purpose) the grasp primary region. An object with neither (bowls: UMD marks no grasp
  or wrap-grasp region on them) has no grasp map; its purpose still counts for detection,
  and grasp-map metrics skip it (counted in `eval/grasp_maps_skipped`).
- **Region map** of an affordance: its primary (rank 1) region (the blade for cut, the head for
  pound, the handle for grasp).
"""

from __future__ import annotations

import io
import re
import zipfile
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from perception.errors import GraspkitError

AFFORDANCES = ["grasp", "cut", "scoop", "contain", "pound", "support", "wrap-grasp"]
PURPOSES = AFFORDANCES[1:]
GRASP, WRAP = 0, 6
NOT_APPLICABLE = 9


def purposes_of(rank: np.ndarray) -> np.ndarray:
    """(6,) bool: which functional affordances have a primary region."""
    return np.array([(rank[..., c] == 1).any() for c in range(1, 7)])


def grasp_map(rank: np.ndarray, purpose: str) -> np.ndarray | None:
    """The rule above; None when the object has no region to hold it by for that purpose."""
    wrap, grasp = rank[..., WRAP] == 1, rank[..., GRASP] == 1
    if purpose in ("contain", "wrap-grasp") and wrap.any():
        return wrap
    return grasp if grasp.any() else None


def region_maps(rank: np.ndarray) -> np.ndarray:
    """(7, H, W) bool primary regions."""
    return np.moveaxis(rank == 1, -1, 0)


@dataclass
class UMDSample:
    name: str  # instance, e.g. hammer_01
    category: str
    rgb: np.ndarray  # HxWx3 uint8
    depth: np.ndarray  # HxW float32 metres, NaN = none
    rank: np.ndarray  # HxWx7 uint8


_RGB = re.compile(r"(?P<inst>(?P<cat>[a-z]+)_\d+)_(?P<frame>\d+)_rgb\.jpg$")


def _decode_image(raw: bytes, flags: int, what: str) -> np.ndarray:
    image = cv2.imdecode(np.frombuffer(raw, np.uint8), flags)
    if image is None:
        raise GraspkitError(f"{what} is not a readable image")
    return image


def _load_rank(raw: bytes, name: str) -> np.ndarray:
    if name.endswith(".npy"):
        rank = np.load(io.BytesIO(raw), allow_pickle=False)
    else:
        from scipy.io import loadmat

        mat = loadmat(io.BytesIO(raw))
        key = next((k for k in mat if not k.startswith("__")), None)
        if key is None:
            raise GraspkitError(f"{name}: no array inside")
        rank = mat[key]
    if rank.ndim != 3 or rank.shape[2] != 7:
        raise GraspkitError(f"{name}: label_rank must be HxWx7, got {rank.shape}")
    return rank.astype(np.uint8)


class _Source:
    """Files by relative path from a folder or a zip archive."""

    def __init__(self, root: Path):
        self.root = root
        if root.is_file() and zipfile.is_zipfile(root):
            self.zip = zipfile.ZipFile(root)
            self.names = self.zip.namelist()
        elif root.is_dir():
            self.zip = None
            self.names = [str(p.relative_to(root)) for p in root.rglob("*") if p.is_file()]
        else:
            raise GraspkitError(f"UMD data not found (a folder or UMD_i.zip): {root}")

    def read(self, name: str) -> bytes:
        return self.zip.read(name) if self.zip else (self.root / name).read_bytes()


def load_umd(root: str | Path, categories: list[str] | None = None, max_side: int | None = None) -> list[UMDSample]:
    src = _Source(Path(root))
    names = set(src.names)
    samples = []
    for name in sorted(src.names):
        m = _RGB.search(name)
        if not m:
            continue
        if categories and m["cat"] not in categories:
            continue
        stem = name[: -len("rgb.jpg")]
        rank_name = next((stem + s for s in ("label_rank.npy", "label_rank.mat") if stem + s in names), None)
        if rank_name is None:
            continue  # full UMD: only a subset of frames is hand-labelled
        rgb = _decode_image(src.read(name), cv2.IMREAD_COLOR, name)[:, :, ::-1]
        rank = _load_rank(src.read(rank_name), rank_name)
        depth_name = stem + "depth.png"
        if depth_name in names:
            d = _decode_image(src.read(depth_name), cv2.IMREAD_ANYDEPTH, depth_name).astype(np.float32) / 1000.0
            d[d <= 0] = np.nan
        else:
            d = np.full(rgb.shape[:2], np.nan, np.float32)
        if rank.shape[:2] != rgb.shape[:2] or d.shape != rgb.shape[:2]:
            raise GraspkitError(f"{name}: rgb {rgb.shape[:2]}, depth {d.shape} and labels {rank.shape[:2]} differ in size")
        if max_side and max(rgb.shape[:2]) > max_side:
            s = max_side / max(rgb.shape[:2])
            size = (round(rgb.shape[1] * s), round(rgb.shape[0] * s))
            rgb = cv2.resize(rgb, size, interpolation=cv2.INTER_AREA)
            d = cv2.resize(d, size, interpolation=cv2.INTER_NEAREST)
            rank = cv2.resize(rank, size, interpolation=cv2.INTER_NEAREST)
        samples.append(UMDSample(m["inst"], m["cat"], np.ascontiguousarray(rgb), d, rank))
    if not samples:
        raise GraspkitError(f"no labelled UMD samples under {root}")
    return samples
