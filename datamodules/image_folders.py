"""Class-per-folder image datasets (Caltech-101's `101_ObjectCategories/<class>/*.jpg`,
TrashNet's `<class>/<class>N.jpg`): the vendored subsets and the full originals alike."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from perception.errors import GraspkitError
from perception.image_io import read_rgb, shrink_to

EXTENSIONS = (".jpg", ".jpeg", ".png", ".bmp")


@dataclass
class ImageFolderDataset:
    root: Path
    label_names: list[str]
    paths: list[Path]
    images: np.ndarray  # object array of HxWx3 uint8 RGB
    labels: np.ndarray


def load_image_folders(root: str | Path, classes: list[str] | None = None, max_side: int = 256,
                       min_classes: int = 2) -> ImageFolderDataset:
    """Class-per-folder images; a classifier's data needs `min_classes` (an open-set unknown
    set may be one class)."""
    root = Path(root)
    if not root.is_dir():
        raise GraspkitError(f"image dataset folder not found: {root}")
    available = sorted(p.name for p in root.iterdir() if p.is_dir() and not p.name.startswith("."))
    names = list(classes) if classes else available
    missing = [c for c in names if c not in available]
    if missing:
        raise GraspkitError(f"{root}: no class folder(s) {missing}; found {available[:12]}")
    if len(names) < min_classes:
        raise GraspkitError(f"{root}: need at least {min_classes} classes, found {names}")
    paths, images, labels = [], [], []
    for k, name in enumerate(names):
        files = sorted(p for p in (root / name).iterdir() if p.suffix.lower() in EXTENSIONS)
        if not files:
            raise GraspkitError(f"{root / name}: no images ({', '.join(EXTENSIONS)})")
        for path in files:
            # Grayscale images occur in Caltech-101; they are real colourless photos, so they
            # are expanded to three equal channels rather than refused.
            images.append(shrink_to(read_rgb(path, allow_gray=True), max_side))
            paths.append(path)
            labels.append(k)
    array = np.empty(len(images), dtype=object)
    array[:] = images
    return ImageFolderDataset(root, names, paths, array, np.asarray(labels, dtype=int))
