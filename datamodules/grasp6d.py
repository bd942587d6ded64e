"""6-DoF grasp labels from physics (sim/labels6d.py) as the volumetric grasp net's data: one
input per scene (its TSDF grid, perception.grasp6d.observation_grid), its executed grasps as the
targets (perception.grasp6d.targets), VGN's quarter-turn augmentation about the vertical.

The grids are not in the label records: they are rebuilt from them (the objects re-posed, the
view re-rendered with its noise seed) once, in parallel, and cached per shard in `cache_dir`.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import lightning as L
import numpy as np
import torch
from torch.utils.data import Dataset

from datamodules.sampling import shuffled_loader
from perception.errors import GraspkitError
from perception.grasp6d import rotate_quarter, targets


def _shard_grids(folder: str, shard: str, resolution: int, cache: str) -> str:
    """Rebuild one shard's grids into the cache (a joblib job); returns the cache file."""
    from perception.native import quiet_c_output
    from sim.config import SimConfig
    from sim.labels6d import object_sets, read_shard, scene_tsdf
    from perception.cache import atomic_path

    path = Path(cache)
    if path.is_file():
        return str(path)
    manifest = json.loads((Path(folder) / "manifest.json").read_text())
    cfg, sets = SimConfig.from_dict(manifest["sim"]), object_sets()
    scenes = read_shard(Path(folder) / shard, manifest["object_names"])
    with quiet_c_output():
        grids = np.stack([scene_tsdf(s, cfg, sets, resolution) for s in scenes]).astype(np.float16)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, grids=grids, seeds=np.array([s["seed"] for s in scenes]))
    return str(path)


class SceneGraspSet(Dataset):
    def __init__(self, grids, targets_, rotate: bool):
        self.grids, self.targets, self.rotate = list(grids), list(targets_), bool(rotate)

    def __len__(self) -> int:
        return len(self.grids)

    def __getitem__(self, i):
        grid, t = np.asarray(self.grids[i], np.float32), self.targets[i]
        if self.rotate:
            grid, t = rotate_quarter(grid, t, int(torch.randint(4, (1,))))  # the global stream (resume replays it)
        return grid, t


def collate(items) -> tuple:
    """Grids (B, 1, R, R, R) and every grasp of the batch with its scene's place in it."""
    grids = torch.from_numpy(np.stack([g for g, _ in items])[:, None])
    scene = torch.from_numpy(np.concatenate([np.full(len(t.label), k) for k, (_, t) in enumerate(items)]).astype(np.int64))
    cat = lambda f, dt: torch.from_numpy(np.concatenate([getattr(t, f) for _, t in items]).astype(dt))  # noqa: E731
    return grids, scene, cat("idx", np.int64), cat("label", np.float32), cat("quats", np.float32), cat("width", np.float32)


class Grasp6DDataModule(L.LightningDataModule):
    label_names = ("grasp",)  # one output kind; the protocol runner's estimator API wants labels

    def __init__(self, root: str, name: str = "labels6d", resolution: int = 40, max_scenes: int | None = None,
                 rule: str = "vgn", rotate: bool = True, batch_size: int = 8, seed: int = 0, num_workers: int = 0,
                 jobs: int = 2, cache_dir: str = ".cache/grasp6d"):
        super().__init__()
        self.root, self.name, self.resolution = root, name, int(resolution)
        self.max_scenes, self.rule, self.rotate = max_scenes, rule, bool(rotate)
        self.batch_size, self.seed, self.num_workers, self.jobs = int(batch_size), int(seed), int(num_workers), int(jobs)
        self.cache_dir = cache_dir
        self.scenes = None

    def _cache(self, shard: str, manifest: dict) -> Path:
        key = json.dumps({k: manifest[k] for k in ("version", "seed", "labels", "sim", "object_sets")}, sort_keys=True)
        digest = hashlib.sha1(f"{key}|{self.resolution}|{manifest['shards'][shard]['seeds']}".encode()).hexdigest()[:16]
        return Path(self.cache_dir) / f"{Path(shard).stem}_{digest}.npz"

    def folders(self) -> list[Path]:
        """The label folders (`root`: one folder or a list of them, their scenes in that order)."""
        roots = [self.root] if isinstance(self.root, (str, Path)) else list(self.root)
        if not roots:
            raise GraspkitError("data.root names no label folder")
        return [Path(r) for r in roots]

    def setup(self, stage: str | None = None) -> None:
        if self.scenes is not None:
            return
        from joblib import Parallel, delayed
        from tqdm.auto import tqdm

        from sim.labels import read_manifest
        from sim.labels6d import read_scenes

        by_seed, jobs, manifests = {}, [], []
        for folder in self.folders():
            scenes = read_scenes(folder)
            manifest = read_manifest(folder)
            manifests.append(manifest)
            for sc in scenes:
                if sc["seed"] in by_seed:
                    raise GraspkitError(f"{folder}: scene seed {sc['seed']} is also in an earlier label folder "
                                        "(label folders need distinct labels6d.seed)")
                by_seed[sc["seed"]] = sc
            shards = sorted(manifest["shards"])
            jobs += [delayed(_shard_grids)(str(folder), sh, self.resolution, str(self._cache(sh, manifest))) for sh in shards]
        if self.max_scenes is not None:  # whole shards, as few as hold the first max_scenes scenes
            per = manifests[0]["labels"]["scenes_per_shard"]
            jobs = jobs[: max(1, -(-int(self.max_scenes) // per))]
        files = list(tqdm(Parallel(n_jobs=self.jobs, return_as="generator")(jobs), total=len(jobs), unit="shard",
                          desc="TSDFs from the label records", disable=None))
        grids, seeds = [], []
        for f in files:
            with np.load(f) as z:
                grids += list(z["grids"])
                seeds += z["seeds"].tolist()
        if self.max_scenes is not None:
            grids, seeds = grids[: int(self.max_scenes)], seeds[: int(self.max_scenes)]
        self.scenes = [by_seed[s] for s in seeds]
        self.inputs = np.empty(len(grids), dtype=object)
        self.inputs[:] = grids
        self.targets = np.empty(len(grids), dtype=object)
        self.targets[:] = [targets(s["grasps"], self.rule, self.resolution) for s in self.scenes]
        self.groups = np.array(seeds)
        if not len(self.inputs):
            raise GraspkitError(f"{', '.join(map(str, self.folders()))}: no labelled scenes")
        self.manifests = manifests

    def encode(self, grids) -> torch.Tensor:
        return torch.from_numpy(np.stack([np.asarray(g, np.float32) for g in grids])[:, None])

    def set_fold(self, grids, targets_, extra_inputs=()) -> None:
        self.train_set = SceneGraspSet(grids, targets_, self.rotate)

    def model_kwargs(self) -> dict:
        return {"resolution": self.resolution}

    def train_dataloader(self):
        return shuffled_loader(self.train_set, self.batch_size, self.seed, num_workers=self.num_workers,
                               collate_fn=collate)

    def val_dataloader(self):
        return []

    def export_metadata(self, folder) -> dict:
        return {"resolution": self.resolution}

    def card(self) -> dict:
        """What the export's model.json says of its labels."""
        t = [x for x in self.targets]
        grasps = int(sum(len(x.label) for x in t))
        return {"scenes": int(len(self.inputs)), "grasps": grasps,
                "positive_share": round(float(sum(x.label.sum() for x in t)) / max(grasps, 1), 4),
                "rule": self.rule, "labels_version": self.manifests[0].get("version"),
                "folders": [f.name for f in self.folders()]}
