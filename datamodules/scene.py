"""LightningDataModule for scene-object classification (the scene-parsing task's classifier).

It owns the dataset (images, labels, class names) used by every model of the task; for neural
models, one fold at a time: the training images as a resized uint8 tensor and the loaders.
Classical models receive the images themselves (object array of RGB arrays).
"""

from __future__ import annotations

import lightning as L
import numpy as np
import torch
from torch.utils.data import DataLoader, TensorDataset

from datamodules.preprocessing import encode_rgb
from datamodules.sampling import shuffled_loader
from datamodules.image_folders import load_image_folders
from perception.errors import GraspkitError
from perception.segmentation import EdgeSegmenter, Instance, crop


def images_to_tensor(images, size: int, keep_aspect: bool = False) -> torch.Tensor:
    """`datamodules.preprocessing.encode_rgb` as a tensor (what the crop CNN trains on)."""
    return torch.from_numpy(encode_rgb(images, size, keep_aspect))


class SceneImageDataModule(L.LightningDataModule):
    def __init__(self, root: str, name: str = "images", classes: list[str] | None = None, image_size: int = 96,
                 max_side: int = 256, batch_size: int = 32, val_fraction: float = 0.0, seed: int = 0,
                 num_workers: int = 0, segment: str = "none", segmentation: dict | None = None,
                 crop_margin: float = 0.1, keep_aspect: bool = False):
        """`segment`: "none" classifies whole images (the paper's training images); "edge" first
        crops each image to the objects the paper's edge segmentation finds (as predict.py does
        in a scene), with `segmentation` the EdgeSegmenter settings."""
        super().__init__()
        if segment not in ("none", "edge"):
            raise GraspkitError(f"data.segment must be none or edge, not {segment!r}")
        self.segment, self.segmentation, self.crop_margin = segment, dict(segmentation or {}), float(crop_margin)
        self.root, self.name, self.classes = root, name, list(classes) if classes else None
        if not isinstance(keep_aspect, bool):  # bool("no") is True: a typo must not flip the setting
            raise GraspkitError(f"data.keep_aspect must be true or false, not {keep_aspect!r}")
        self.image_size, self.max_side, self.keep_aspect = int(image_size), int(max_side), keep_aspect
        self.batch_size, self.val_fraction, self.seed, self.num_workers = batch_size, val_fraction, seed, num_workers
        self.dataset = None

    def setup(self, stage: str | None = None) -> None:
        if self.dataset is None:
            self.dataset = load_image_folders(self.root, self.classes, self.max_side)
            self.inputs = self.dataset.images
            if self.segment == "edge":
                crops = np.empty(len(self.inputs), dtype=object)  # ragged: one array per image
                for i, im in enumerate(self.inputs):
                    crops[i] = self._object_crop(im)
                self.inputs = crops
            self.labels = self.dataset.labels
            self.label_names = self.dataset.label_names

    def _object_crop(self, rgb: np.ndarray) -> np.ndarray:
        """The box around every segmented component (the whole image if none is found)."""
        seg = EdgeSegmenter(**self.segmentation)(rgb)
        if not seg.instances:
            return rgb
        boxes = np.array([inst.bbox for inst in seg.instances])
        x0, y0 = boxes[:, 0].min(), boxes[:, 1].min()
        x1, y1 = (boxes[:, 0] + boxes[:, 2]).max(), (boxes[:, 1] + boxes[:, 3]).max()
        union = Instance(np.zeros(rgb.shape[:2], bool), (int(x0), int(y0), int(x1 - x0), int(y1 - y0)), 0)
        return crop(rgb, union, self.crop_margin)

    def encode(self, images) -> torch.Tensor:
        return images_to_tensor(images, self.image_size, self.keep_aspect)

    def set_fold(self, images, labels, extra_inputs=()) -> None:
        x = self.encode(images)
        y = torch.as_tensor(np.asarray(labels), dtype=torch.long)
        n_val = int(round(self.val_fraction * len(y)))
        order = torch.randperm(len(y), generator=torch.Generator().manual_seed(self.seed))
        self.train_set = TensorDataset(x[order[n_val:]], y[order[n_val:]])
        self.val_set = TensorDataset(x[order[:n_val]], y[order[:n_val]]) if n_val else None

    def export_metadata(self, folder) -> dict:
        """A net export's preprocessing: the crops' size and aspect rule."""
        return {"image_size": self.image_size, "keep_aspect": self.keep_aspect}

    def model_kwargs(self) -> dict:
        return {"num_classes": len(self.label_names)}

    def train_dataloader(self):
        return shuffled_loader(self.train_set, self.batch_size, self.seed, num_workers=self.num_workers, drop_last=len(self.train_set) > self.batch_size)

    def val_dataloader(self):
        return [] if self.val_set is None else DataLoader(self.val_set, batch_size=self.batch_size)
