"""6-DoF grasp labels from physics (sim/labels6d.py) as the grasp scorer's data: one input per
executed grasp, the points in its gripper frame marked observed surface or unknown space the
swept hand enters, with a few global features (perception.grasp_candidates `encode`); targets
per grasp: success under VGN's rule, under the strict rule (-1 where the record does not say),
the failure cause (sim.labels6d `scorer_labels`). Split by scene (`groups`: the scene seeds).

The inputs are not in the label records: they are rebuilt from them (the objects re-posed, the
view re-rendered with its noise seed) once, in parallel, and cached per shard in `cache_dir`.
Training turns a random half of each batch half a turn about the approach (the same grasp, the
fingers swapped).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict
from pathlib import Path

import lightning as L
import numpy as np
import torch
from torch.utils.data import Dataset

from datamodules.sampling import shuffled_loader
from perception.errors import GraspkitError
from perception.grasp_candidates import CandidateConfig, half_turn, input_size

DATA_VERSION = 1  # bump when the encoding of a candidate changes: cached inputs are rebuilt


def _shard_inputs(folder: str, shard: str, ccfg: dict, cache: str) -> str:
    """Rebuild one shard's scorer inputs into the cache (a joblib job); returns the cache file."""
    from perception.cache import atomic_path
    from perception.native import quiet_c_output
    from sim.config import SimConfig
    from sim.labels6d import object_sets, read_shard, scene_candidates

    path = Path(cache)
    if path.is_file():
        return str(path)
    manifest = json.loads((Path(folder) / "manifest.json").read_text())
    cfg, cc = SimConfig.from_dict(manifest["sim"]), CandidateConfig.from_dict(ccfg)
    sets = object_sets(cfg.protocol.objects)
    xs, ys, seeds = [], [], []
    with quiet_c_output():
        for s in read_shard(Path(folder) / shard, manifest["object_names"]):
            x, y = scene_candidates(s, cfg, sets, cc)
            xs.append(x.astype(np.float16))
            ys.append(y)
            seeds.append(np.full(len(y), s["seed"], np.int64))
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, x=np.concatenate(xs), y=np.concatenate(ys), seed=np.concatenate(seeds))
    return str(path)


class CandidateSet(Dataset):
    def __init__(self, x, y, cfg: CandidateConfig, turn: bool):
        self.x, self.y, self.cfg, self.turn = x, y, cfg, bool(turn)

    def __len__(self) -> int:
        return len(self.x)

    def __getitem__(self, i):
        return i


class GraspScorerDataModule(L.LightningDataModule):
    kind = "scorer"  # the grasp6d task's candidate scorer (the volumetric net's data: datamodules/grasp6d.py)
    label_names = ("vgn", "strict")

    def __init__(self, root, name: str = "grasp_candidates", candidates: dict | None = None, max_scenes: int | None = None,
                 batch_size: int = 256, seed: int = 0, num_workers: int = 0, jobs: int = 2,
                 cache_dir: str = ".cache/grasp_scorer", turn: bool = True):
        super().__init__()
        self.root, self.name = root, name
        self.cfg = CandidateConfig.from_dict(candidates)
        self.max_scenes, self.batch_size, self.seed = max_scenes, int(batch_size), int(seed)
        self.num_workers, self.jobs, self.cache_dir, self.turn = int(num_workers), int(jobs), cache_dir, bool(turn)
        self.inputs = None

    def folders(self) -> list[Path]:
        roots = [self.root] if isinstance(self.root, (str, Path)) else list(self.root)
        if not roots:
            raise GraspkitError("data.root names no label folder")
        return [Path(r) for r in roots]

    def _cache(self, shard: str, manifest: dict) -> Path:
        key = json.dumps({k: manifest[k] for k in ("version", "seed", "labels", "sim", "object_sets")}, sort_keys=True)
        body = f"{key}|{json.dumps(asdict(self.cfg), sort_keys=True)}|{DATA_VERSION}|{manifest['shards'][shard]['seeds']}"
        return Path(self.cache_dir) / f"{Path(shard).stem}_{hashlib.sha1(body.encode()).hexdigest()[:16]}.npz"

    def setup(self, stage: str | None = None) -> None:
        if self.inputs is not None:
            return
        from joblib import Parallel, delayed
        from tqdm.auto import tqdm

        from sim.labels import read_manifest

        jobs, self.manifests, per = [], [], None
        for folder in self.folders():
            manifest = read_manifest(folder)
            if manifest is None or manifest.get("kind") != "labels6d":
                raise GraspkitError(f"{folder} holds no 6-DoF grasp labels (sim/labels6d.py manifest.json)")
            self.manifests.append(manifest)
            per = per or manifest["labels"]["scenes_per_shard"]
            jobs += [delayed(_shard_inputs)(str(folder), sh, asdict(self.cfg), str(self._cache(sh, manifest)))
                     for sh in sorted(manifest["shards"])]
        if self.max_scenes is not None:  # whole shards, as few as hold the first max_scenes scenes
            jobs = jobs[: max(1, -(-int(self.max_scenes) // per))]
        files = list(tqdm(Parallel(n_jobs=self.jobs, return_as="generator")(jobs), total=len(jobs), unit="shard",
                          desc="scorer inputs from the label records", disable=None))
        xs, ys, seeds = [], [], []
        for f in files:
            with np.load(f) as z:
                xs.append(z["x"])
                ys.append(z["y"])
                seeds.append(z["seed"])
        x, y, s = np.concatenate(xs), np.concatenate(ys), np.concatenate(seeds)
        if self.max_scenes is not None:
            keep = np.isin(s, np.unique(s)[: int(self.max_scenes)])
            x, y, s = x[keep], y[keep], s[keep]
        if not len(x):
            raise GraspkitError(f"{', '.join(map(str, self.folders()))}: no executed grasps")
        self.features = x  # (N, input_size) float16; `inputs` are its rows (views: the protocol runner
        self.inputs = np.empty(len(x), dtype=object)  # indexes an object array, which a 2-D array would become)
        self.inputs[:] = list(x)
        self.targets, self.groups = y, s

    def encode(self, x) -> torch.Tensor:
        return torch.from_numpy(np.stack([np.asarray(r, np.float32) for r in x]) if len(x) else
                                np.zeros((0, input_size(self.cfg)), np.float32))

    def set_fold(self, x, y, extra_inputs=()) -> None:
        self.train_set = CandidateSet(np.stack(list(x)), np.stack(list(y)), self.cfg, self.turn)

    def collate(self, idx) -> tuple:
        idx = np.asarray(idx)
        x = np.asarray(self.train_set.x[idx], np.float32)
        if self.train_set.turn:
            flip = torch.rand(len(idx)).numpy() < 0.5  # the global stream (resume replays it)
            x[flip] = half_turn(x[flip], self.cfg)
        return torch.from_numpy(x), torch.from_numpy(np.asarray(self.train_set.y[idx], np.int64))

    def model_kwargs(self) -> dict:
        return {"points": int(self.cfg.surface_points) + int(self.cfg.unknown_points), "input_size": input_size(self.cfg)}

    def train_dataloader(self):
        return shuffled_loader(self.train_set, self.batch_size, self.seed, num_workers=self.num_workers,
                               collate_fn=self.collate)

    def val_dataloader(self):
        return []

    def export_metadata(self, folder) -> dict:
        return {"kind": self.kind, "candidates": asdict(self.cfg)}

    def card(self) -> dict:
        """What the export's model.json says of its labels."""
        y = self.targets
        vgn, strict = y[:, 0] >= 0, y[:, 1] >= 0
        return {"scenes": int(len(np.unique(self.groups))), "grasps": int(len(y)),
                "vgn_labelled": int(vgn.sum()), "positive_share": round(float(y[vgn, 0].mean()), 4) if vgn.any() else None,
                "strict_labelled": int(strict.sum()),
                "strict_positive_share": round(float(y[strict, 1].mean()), 4) if strict.any() else None,
                "labels_version": self.manifests[0].get("version"), "folders": [f.name for f in self.folders()]}
