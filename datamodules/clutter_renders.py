"""Randomized renders of cluttered tables from the train meshes, the learned segmenter's data
(perception/clutter.py with its RandomizeConfig; the sensor models and distractor kinds held out
for evaluation are not drawn here). Each scene is encoded once (perception/instance_seg.py:
the same input predict builds) and cached under `cache_dir` by its settings, so a second run
with the same settings renders nothing. Training samples are random crops (`crop: null`: the
whole images) with random flips (the offsets' signs flip with them); validation scenes (other
seeds, the same train meshes) are whole images."""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict
from pathlib import Path

import lightning as L
import numpy as np
import torch
from torch.utils.data import DataLoader, Dataset
from tqdm.auto import tqdm

from datamodules.sampling import shuffled_loader
from perception.cache import cached_file
from perception.errors import GraspkitError

DATA_VERSION = 2  # bump when the renders or their encoding change (a trained segmenter's cache key holds it)


def _render_one(mesh_dir: str, names: tuple, seed: int, randomize: dict | None, inputs: str, stride: int):
    from perception.clutter import ClutterConfig, RandomizeConfig, render_clutter
    from perception.instance_seg import encode, pad_to, targets

    meshes = _meshes(mesh_dir, names)
    cfg = ClutterConfig(randomize=RandomizeConfig(**randomize) if randomize is not None else None)
    scene = render_clutter(meshes, cfg, seed=seed)
    x = pad_to(encode(scene.rgb, scene.depth, scene.K, inputs, stride))
    y = pad_to(targets(scene.labels, stride))
    return x.astype(np.float16), y.astype(np.float16)


_MESHES: dict = {}


def _meshes(mesh_dir: str, names: tuple) -> dict:
    from perception.clutter import load_meshes

    key = (mesh_dir, names)
    if key not in _MESHES:
        _MESHES.clear()
        _MESHES[key] = load_meshes([Path(mesh_dir) / f"{n}.ply" for n in names])
    return _MESHES[key]


class _Crops(Dataset):
    def __init__(self, x: np.ndarray, y: np.ndarray, crop: tuple[int, int], seed: int):
        self.x, self.y, self.crop, self.seed, self.draws = x, y, crop, seed, 0

    def __len__(self):
        return len(self.x)

    def __getitem__(self, i):
        self.draws += 1  # a fresh crop each epoch, the same sequence for one seed (no loader workers)
        rng = np.random.default_rng([self.seed, self.draws, i])
        x, y = self.x[i].astype(np.float32), self.y[i].astype(np.float32)
        ch, cw = self.crop
        top, left = int(rng.integers(0, x.shape[1] - ch + 1)), int(rng.integers(0, x.shape[2] - cw + 1))
        x, y = x[:, top:top + ch, left:left + cw].copy(), y[:, top:top + ch, left:left + cw].copy()
        if rng.random() < 0.5:  # left-right: dx changes sign
            x, y = x[:, :, ::-1].copy(), y[:, :, ::-1].copy()
            y[2] = -y[2]
        if rng.random() < 0.5:  # up-down: dy changes sign
            x, y = x[:, ::-1].copy(), y[:, ::-1].copy()
            y[3] = -y[3]
        return torch.from_numpy(x), torch.from_numpy(y)


class ClutterRenderData(L.LightningDataModule):
    def __init__(self, meshes_dir: str, scenes: int = 480, val_scenes: int = 32, seed: int = 0, test_every: int = 4,
                 sensors: tuple = ("calibrated", "structured_light"), distractors: tuple = ("wall", "gripper", "hanging", "bin", "kuka"),
                 plain_share: float = 0.25, inputs: str = "rgbd", stride: int = 2, crop: tuple | None = (192, 256),
                 batch_size: int = 8, n_jobs: int = 2, cache_dir: str = ".cache/clutter_renders", name: str = "clutter_renders"):
        super().__init__()
        self.meshes_dir, self.scenes, self.val_scenes, self.seed = str(meshes_dir), int(scenes), int(val_scenes), int(seed)
        self.test_every, self.inputs, self.stride = int(test_every), inputs, int(stride)
        self.crop = tuple(crop) if crop else None  # None: whole images
        self.plain_share, self.batch_size, self.n_jobs, self.name = float(plain_share), int(batch_size), int(n_jobs), name
        self.cache_dir = Path(cache_dir)
        from perception.clutter import RandomizeConfig

        from perception.sensors import SENSORS

        known = RandomizeConfig().distractors
        for kind, names, allowed in (("sensor", sensors, SENSORS), ("distractor", distractors, known)):
            bad = [n for n in names if n not in allowed]
            if bad or not names:
                raise GraspkitError(f"segmenter data: unknown {kind} {bad or '(none given)'} ({', '.join(allowed)})")
        if inputs not in ("rgbd", "depth"):
            raise GraspkitError(f"segmenter data: inputs must be rgbd or depth, not {inputs!r}")
        self.randomize = asdict(RandomizeConfig(sensors=tuple(sensors), distractors=tuple(distractors)))

    def mesh_names(self) -> list[str]:
        from perception.clutter import mesh_split

        paths = sorted(Path(self.meshes_dir).glob("*.ply"))
        if not paths:
            raise GraspkitError(f"no .ply meshes in {self.meshes_dir} for the segmenter's renders")
        return mesh_split([p.stem for p in paths], self.test_every)["train"]

    def card(self) -> dict:
        """What the data is: the export's model card names it."""
        return {"name": self.name, "version": DATA_VERSION, "scenes": self.scenes, "val_scenes": self.val_scenes,
                "seed": self.seed, "meshes": self.mesh_names(), "randomize": self.randomize,
                "plain_share": self.plain_share, "inputs": self.inputs, "stride": self.stride}

    def _render(self, seeds: list[int], plain: list[bool], desc: str) -> tuple[np.ndarray, np.ndarray]:
        from joblib import Parallel, delayed

        names = tuple(self.mesh_names())
        jobs = (delayed(_render_one)(self.meshes_dir, names, s, None if p else self.randomize, self.inputs, self.stride)
                for s, p in zip(seeds, plain))
        out = list(tqdm(Parallel(n_jobs=self.n_jobs, return_as="generator")(jobs), total=len(seeds), desc=desc,
                        unit="scene", leave=False, disable=None))
        return np.stack([o[0] for o in out]), np.stack([o[1] for o in out])

    def _cached(self, split: str, seeds: list[int], plain: list[bool]) -> tuple[np.ndarray, np.ndarray]:
        key = hashlib.sha1(json.dumps({**self.card(), "split": split, "seeds": seeds, "plain": plain},
                                      sort_keys=True).encode()).hexdigest()[:16]
        path = self.cache_dir / f"{split}_{key}.npz"

        def write(tmp: Path) -> None:
            x, y = self._render(seeds, plain, f"rendering {split} scenes")
            with open(tmp, "wb") as fh:
                np.savez(fh, x=x, y=y)

        with np.load(cached_file(path, write)) as z:
            return z["x"], z["y"]

    def setup(self, stage: str | None = None) -> None:
        if hasattr(self, "train_x"):
            return
        rng = np.random.default_rng(self.seed)
        train_seeds = [self.seed * 100_000 + k for k in range(self.scenes)]
        val_seeds = [self.seed * 100_000 + 90_000 + k for k in range(self.val_scenes)]
        self.train_x, self.train_y = self._cached("train", train_seeds, [bool(b) for b in rng.random(self.scenes) < self.plain_share])
        self.val_x, self.val_y = self._cached("val", val_seeds, [k % 4 == 0 for k in range(self.val_scenes)])
        crop = self.crop or tuple(self.train_x.shape[2:])
        if self.train_x.shape[2] < crop[0] or self.train_x.shape[3] < crop[1]:
            raise GraspkitError(f"segmenter crop {crop} is larger than the encoded renders {self.train_x.shape[2:]}")
        self._train = _Crops(self.train_x, self.train_y, crop, self.seed)

    def train_dataloader(self):
        return shuffled_loader(self._train, self.batch_size, self.seed)

    def val_dataloader(self):
        ds = torch.utils.data.TensorDataset(torch.from_numpy(self.val_x.astype(np.float32)),
                                            torch.from_numpy(self.val_y.astype(np.float32)))
        return DataLoader(ds, batch_size=4)
