"""LightningDataModule for the purpose-map task on UMD-i (or the full UMD).

It owns the dataset for every model of the task: inputs (RGB uint8 images; RGB + depth as
float32 HxWx4 when `use_depth`), categories, and per-image targets {purposes (6,) bool,
grasp_maps {purpose: HxW bool or None} for the image's purposes, regions (7, H, W) bool}.
For neural models, one fold at a time: fixed-size tensors and the loaders.
"""

from __future__ import annotations

import cv2
import lightning as L
import numpy as np
import torch
from torch.utils.data import TensorDataset

from datamodules.preprocessing import depth_channel, encode_rgbd
from datamodules.sampling import shuffled_loader
from datamodules.umd import AFFORDANCES, PURPOSES, grasp_map, load_umd, purposes_of, region_maps


def targets_of(rank: np.ndarray) -> dict:
    purposes = purposes_of(rank)
    return {
        "purposes": purposes,
        "grasp_maps": {p: grasp_map(rank, p) for p, on in zip(PURPOSES, purposes) if on},
        "regions": region_maps(rank),
    }


def encode_images(images, size: int) -> torch.Tensor:
    """`datamodules.preprocessing.encode_rgbd` as a tensor (what the heatmap CNN trains on)."""
    return torch.from_numpy(encode_rgbd(images, size))


def encode_targets(targets, size: int):
    """purposes (N, 6), grasp (N, 6, S, S), grasp_valid (N, 6), regions (N, 7, S, S) as float."""
    n = len(targets)
    purposes = torch.zeros(n, len(PURPOSES))
    grasp = torch.zeros(n, len(PURPOSES), size, size)
    valid = torch.zeros(n, len(PURPOSES))
    regions = torch.zeros(n, len(AFFORDANCES), size, size)
    for i, t in enumerate(targets):
        purposes[i] = torch.as_tensor(t["purposes"], dtype=torch.float32)
        for j, p in enumerate(PURPOSES):
            m = t["grasp_maps"].get(p)
            if m is not None:
                grasp[i, j] = torch.from_numpy(cv2.resize(m.astype(np.uint8), (size, size), interpolation=cv2.INTER_NEAREST))
                valid[i, j] = 1.0
        for j in range(len(AFFORDANCES)):
            regions[i, j] = torch.from_numpy(cv2.resize(t["regions"][j].astype(np.uint8), (size, size), interpolation=cv2.INTER_NEAREST))
    return purposes, grasp, valid, regions


class PurposeDataModule(L.LightningDataModule):
    def __init__(self, root: str, categories: list[str] | None = None, max_side: int | None = 400,
                 use_depth: bool = False, image_size: int = 64, batch_size: int = 8, seed: int = 0,
                 num_workers: int = 0, name: str = "umd_i"):
        super().__init__()
        self.root, self.categories, self.max_side = root, categories, max_side
        self.use_depth, self.image_size, self.batch_size = use_depth, int(image_size), batch_size
        self.seed, self.num_workers, self.name = seed, num_workers, name
        self.label_names = list(PURPOSES)
        self.samples = None

    def setup(self, stage: str | None = None) -> None:
        if self.samples is not None:
            return
        self.samples = load_umd(self.root, self.categories, self.max_side)
        inputs = np.empty(len(self.samples), dtype=object)
        for i, s in enumerate(self.samples):
            inputs[i] = np.dstack([s.rgb.astype(np.float32), depth_channel(s.depth)]) if self.use_depth else s.rgb
        self.inputs = inputs
        self.targets = np.empty(len(self.samples), dtype=object)
        self.targets[:] = [targets_of(s.rank) for s in self.samples]
        self.categories_ = np.array([s.category for s in self.samples])
        self.names = [s.name for s in self.samples]
        self.labels = np.stack([t["purposes"] for t in self.targets])

    @property
    def in_channels(self) -> int:
        return 4 if self.use_depth else 3

    def encode(self, images) -> torch.Tensor:
        return encode_images(images, self.image_size)

    def set_fold(self, images, targets, extra_inputs=()) -> None:
        self.train_set = TensorDataset(self.encode(images), *encode_targets(targets, self.image_size))

    def export_metadata(self, folder) -> dict:
        """A net export's preprocessing (predict resizes to image_size, with depth as a 4th channel)."""
        return {"image_size": self.image_size, "in_channels": self.in_channels}

    def model_kwargs(self) -> dict:
        return {"in_channels": self.in_channels, "num_purposes": len(PURPOSES), "num_regions": len(AFFORDANCES)}

    def train_dataloader(self):
        return shuffled_loader(self.train_set, self.batch_size, self.seed, num_workers=self.num_workers, drop_last=len(self.train_set) > self.batch_size)

    def val_dataloader(self):
        return []
