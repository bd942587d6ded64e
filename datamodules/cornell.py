"""The Cornell Grasping Dataset (Jiang, Moseson, Saxena, ICRA 2011) and the grasp2d datamodule.

Layout: a root with folders `01`-`10` (or one such folder), each holding `pcdNNNNr.png` (RGB),
`pcdNNNNcpos.txt` / `pcdNNNNcneg.txt` (positive / negative rectangles: 4 lines of `x y` corner
pixels each) and, in the full dataset, `pcdNNNN.txt` (the point cloud: an ASCII PCD whose
`index` field is the pixel, row * width + column), turned into a depth image in metres.
A rectangle with a `NaN` corner is skipped whole.

The datamodule holds every image (RGB uint8, or RGB + depth channel as HxWx4 float32) and its
rectangles; per fold it builds the training set, whose samples are drawn fresh each time:
a random rotation, zoom, shift and flip of the image and of its rectangles, then GG-CNN's
maps rendered from the moved rectangles (perception/grasp2d.py).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import lightning as L
import numpy as np
import torch
from torch.utils.data import Dataset

from datamodules.preprocessing import depth_channel, encode_grasp_inputs, grasp_frame, warp_input
from datamodules.sampling import shuffled_loader
from perception.errors import GraspkitError
from perception.grasp2d import render_maps, transform_rects
from perception.image_io import read_rgb

IMAGE = re.compile(r"pcd(\d{4})r\.png$")


@dataclass
class CornellImage:
    name: str  # pcdNNNN
    folder: str  # 01 .. 10
    rgb: np.ndarray  # HxWx3 uint8
    positive: np.ndarray  # (R, 4, 2) corners (x, y), float
    negative: np.ndarray  # (R', 4, 2)
    depth: np.ndarray | None = None  # HxW metres, NaN = no reading


def read_rectangles(path: Path) -> np.ndarray:
    """(R, 4, 2) corners from a cpos/cneg file; rectangles with a NaN corner are skipped."""
    path = Path(path)
    if not path.is_file():
        raise GraspkitError(f"rectangle file not found: {path}")
    rows = []
    for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        if not line.strip():
            continue
        parts = line.split()
        try:
            if len(parts) != 2:
                raise ValueError
            rows.append([float(parts[0]), float(parts[1])])
        except ValueError:
            raise GraspkitError(f"{path}:{n}: expected 'x y', got {line.strip()[:40]!r}") from None
    if len(rows) % 4:
        raise GraspkitError(f"{path}: {len(rows)} corner lines, not a multiple of 4 (4 per rectangle)")
    rects = np.asarray(rows, dtype=np.float64).reshape(-1, 4, 2)
    return rects[np.isfinite(rects).all(axis=(1, 2))]


def read_pcd_depth(path: Path, shape: tuple[int, int]) -> np.ndarray:
    """Cornell's ASCII point cloud -> HxW depth (the z coordinate, millimetres in the files, as
    metres), NaN where no point falls."""
    path = Path(path)
    fields, data_at = None, None
    lines = path.read_text(errors="replace").splitlines()
    for i, line in enumerate(lines[:20]):
        if line.startswith("FIELDS"):
            fields = line.split()[1:]
        if line.startswith("DATA"):
            if line.split()[1:2] != ["ascii"]:
                raise GraspkitError(f"{path}: only ASCII point clouds are read, not {line.strip()!r}")
            data_at = i + 1
            break
    if fields is None or data_at is None or not {"z", "index"} <= set(fields):
        raise GraspkitError(f"{path}: not a Cornell point cloud (needs a FIELDS line with z and index, then DATA ascii)")
    try:
        values = np.loadtxt(lines[data_at:], dtype=np.float64, ndmin=2)
    except ValueError as exc:
        raise GraspkitError(f"{path}: unreadable point rows ({exc})") from None
    if values.size == 0 or values.shape[1] != len(fields):
        raise GraspkitError(f"{path}: point rows do not have the {len(fields)} fields of the header")
    z, index = values[:, fields.index("z")], values[:, fields.index("index")].astype(np.int64)
    h, w = shape
    depth = np.full(h * w, np.nan, dtype=np.float32)
    ok = (index >= 0) & (index < h * w) & np.isfinite(z) & (z > 0)
    depth[index[ok]] = z[ok] / 1000.0
    return depth.reshape(h, w)


def cornell_folders(root: Path, folders=None) -> list[Path]:
    root = Path(root)
    if not root.is_dir():
        raise GraspkitError(f"Cornell data not found: {root}")
    if any(IMAGE.search(p.name) for p in root.iterdir()):
        found = [root]  # one folder given directly
    else:
        found = sorted(p for p in root.iterdir() if p.is_dir() and re.fullmatch(r"\d{2}", p.name))
    if folders is not None:
        wanted = {f"{int(f):02d}" for f in folders}
        found = [p for p in found if p.name in wanted or p == root]
    if not found:
        raise GraspkitError(f"{root} holds no Cornell folder (01-10 with pcdNNNNr.png files)")
    return found


def load_cornell(root, folders=None, max_images: int | None = None, use_depth: bool = True) -> list[CornellImage]:
    """Every image with at least one positive rectangle, in name order."""
    out = []
    for folder in cornell_folders(root, folders):
        for png in sorted(folder.iterdir()):
            m = IMAGE.search(png.name)
            if m is None:
                continue
            stem = png.with_name(f"pcd{m[1]}")
            pos = read_rectangles(Path(f"{stem}cpos.txt"))
            neg_file = Path(f"{stem}cneg.txt")
            neg = read_rectangles(neg_file) if neg_file.is_file() else np.zeros((0, 4, 2))
            if not len(pos):
                continue
            rgb = read_rgb(png)
            pcd = Path(f"{stem}.txt")
            depth = read_pcd_depth(pcd, rgb.shape[:2]) if use_depth and pcd.is_file() else None
            out.append(CornellImage(f"pcd{m[1]}", folder.name, rgb, pos, neg, depth))
            if max_images is not None and len(out) >= max_images:
                return out
    if not out:
        raise GraspkitError(f"no Cornell image with positive rectangles under {root}")
    return out


class GraspTrainingSet(Dataset):
    """Fresh augmented samples: (input (C, crop, crop), maps (4, crop, crop)). The randomness is
    torch's global generator (seeded per fit, kept by resume's RngState)."""

    def __init__(self, images, rects, image_height: int, crop: int, width_norm: float, rotation_deg: float,
                 zoom: tuple, shift: float, flip: bool):
        self.images, self.rects = list(images), list(rects)
        self.image_height, self.crop, self.width_norm = image_height, crop, width_norm
        self.rotation_deg, self.zoom, self.shift, self.flip = rotation_deg, tuple(zoom), shift, flip

    def __len__(self) -> int:
        return len(self.images)

    def _augment(self) -> np.ndarray:
        """A 3x3 map about the crop centre: rotation, zoom, flip, shift (pixels of the crop)."""
        u = torch.rand(5).numpy()
        a = np.radians((2 * u[0] - 1) * self.rotation_deg)
        z = self.zoom[0] + (self.zoom[1] - self.zoom[0]) * u[1]
        sx = -1.0 if self.flip and u[2] < 0.5 else 1.0
        t = (2 * u[3:5] - 1) * self.shift * self.crop
        c = self.crop / 2
        R = np.array([[np.cos(a) * z * sx, -np.sin(a) * z, 0], [np.sin(a) * z * sx, np.cos(a) * z, 0], [0, 0, 1]])
        return np.array([[1, 0, c + t[0]], [0, 1, c + t[1]], [0, 0, 1]]) @ R @ np.array([[1, 0, -c], [0, 1, -c], [0, 0, 1]])

    def __getitem__(self, i):
        image = self.images[i]
        M = (self._augment() @ np.vstack([grasp_frame(image.shape, self.image_height, self.crop), [0, 0, 1]]))[:2]
        x = warp_input(image, M, self.crop)
        maps = render_maps(transform_rects(self.rects[i], M), (self.crop, self.crop), self.width_norm)
        return torch.from_numpy(x), torch.from_numpy(maps)


class CornellDataModule(L.LightningDataModule):
    label_names = ("grasp",)  # one output kind; the protocol runner's estimator API wants labels

    def __init__(self, root: str, folders: list | None = None, max_images: int | None = None, use_depth: bool = True,
                 image_height: int = 240, crop: int = 176, width_norm: float = 32.0, rotation_deg: float = 180.0,
                 zoom: tuple = (0.9, 1.1), shift: float = 0.1, flip: bool = True, batch_size: int = 8, seed: int = 0,
                 num_workers: int = 0, name: str = "cornell"):
        super().__init__()
        self.root, self.folders, self.max_images, self.want_depth = root, folders, max_images, use_depth
        self.image_height, self.crop, self.width_norm = int(image_height), int(crop), float(width_norm)
        self.augment = dict(rotation_deg=float(rotation_deg), zoom=tuple(zoom), shift=float(shift), flip=bool(flip))
        self.batch_size, self.seed, self.num_workers, self.name = batch_size, seed, num_workers, name
        self.samples = None

    def load(self) -> list[CornellImage]:
        """The dataset's images and rectangles (a subclass reads another source)."""
        return load_cornell(self.root, self.folders, self.max_images, self.want_depth)

    def setup(self, stage: str | None = None) -> None:
        if self.samples is not None:
            return
        self.samples = self.load()
        with_depth = [s.depth is not None for s in self.samples]
        if any(with_depth) and not all(with_depth):
            raise GraspkitError("some Cornell images have point clouds and some do not; set data.use_depth=false")
        self.use_depth = all(with_depth)
        inputs = np.empty(len(self.samples), dtype=object)
        inputs[:] = [np.dstack([s.rgb.astype(np.float32), depth_channel(s.depth)]) if self.use_depth else s.rgb
                     for s in self.samples]
        self.inputs = inputs
        self.targets = np.empty(len(self.samples), dtype=object)
        self.targets[:] = [s.positive for s in self.samples]
        self.names = [s.name for s in self.samples]
        self.groups = np.array([s.folder for s in self.samples])

    @property
    def in_channels(self) -> int:
        return 4 if self.use_depth else 3

    def encode(self, images) -> torch.Tensor:
        return torch.from_numpy(encode_grasp_inputs(list(images), self.image_height, self.crop)[0])

    def frames(self, images) -> list[np.ndarray]:
        """Each image's 2x3 map into the net's input (encode's crop), to bring grasps back."""
        return [grasp_frame(im.shape, self.image_height, self.crop) for im in images]

    def set_fold(self, images, targets, extra_inputs=()) -> None:
        self.train_set = GraspTrainingSet(images, targets, self.image_height, self.crop, self.width_norm, **self.augment)

    def model_kwargs(self) -> dict:
        return {"in_channels": self.in_channels}

    def train_dataloader(self):
        return shuffled_loader(self.train_set, self.batch_size, self.seed, num_workers=self.num_workers,
                               drop_last=len(self.train_set) > self.batch_size)

    def val_dataloader(self):
        return []
