"""Labelled views of the real workshop tools as the tool part model's data (sim/tool_views.py): each tool
in `poses` seeded stable poses (dropped and settled in physics), each pose seen from `views` (the tool
protocol's oblique camera and the overhead one) with the protocol's depth noise; one input per view,
the observed cloud's per-point features (perception/tool_parts.py), one region label per point.
Split by tool (`groups`: the tool names), so a fold's model never sees its held-out tools.

The pose seeds (`seed_base` + pose) are apart from the benchmark's rounds (sim/protocol round_seed),
so no training view is a benchmark view even of a tool that a model trains on. Views are rendered
once per tool, in parallel, and cached in `cache_dir`. Training samples `points` points of each
cloud and flips its frame along and across its long axis at random.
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
from perception.tool_parts import CHANNELS, REGIONS, flip, padded, part_features

DATA_VERSION = 2  # bump when the rendering or the features change: cached views are rebuilt


def _render_tool(folder: str, name: str, protocol: str, seeds: list[int], views: list[str], cache: str) -> str:
    from sim.tool_views import protocol_sim_config, tool_views
    from sim.tools import load_tool
    from sim.worlds import CACHE

    path = Path(cache)
    if path.is_file():
        return cache
    asset = load_tool(Path(folder) / name, CACHE)
    sim_cfg = protocol_sim_config(protocol)
    feats, labels, meta = [], [], []
    for s in seeds:
        for v in tool_views(asset, sim_cfg, s, tuple(views)):
            feats.append(part_features(v["points"], v["normals"]))
            labels.append(v["labels"])
            meta.append((s, v["view"]))
    lengths = np.array([len(f) for f in feats], np.int64)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.stem + ".partial.npz")
    # a tool never in view (a flat ruler under the table cut) leaves no view
    np.savez_compressed(tmp, features=np.concatenate(feats) if feats else np.zeros((0, CHANNELS), np.float32),
                        labels=np.concatenate(labels) if labels else np.zeros(0, np.int8), lengths=lengths,
                        seeds=np.array([m[0] for m in meta]), views=np.array([m[1] for m in meta]))
    tmp.replace(path)
    return cache


class Views(Dataset):
    def __init__(self, x, y):
        self.x, self.y = x, y

    def __len__(self) -> int:
        return len(self.x)

    def __getitem__(self, i):
        return i


class ToolPartsDataModule(L.LightningDataModule):
    kind = "parts"  # the grasp6d task's tool part model (graspkit.tasks.grasp6d.parts)
    label_names = REGIONS

    def __init__(self, tools_dir, name: str = "tool_parts", tools: list[str] | None = None, poses: int = 24,
                 views=("side", "overhead"), protocol: str = "tools", seed_base: int = 900000, points: int = 1024,
                 batch_size: int = 16, seed: int = 0, num_workers: int = 0, jobs: int = 2,
                 cache_dir: str = ".cache/tool_parts"):
        super().__init__()
        self.tools_dir, self.name, self.tools = Path(tools_dir), name, None if tools is None else list(tools)
        self.poses, self.views, self.protocol = int(poses), list(views), str(protocol)
        self.seed_base, self.points, self.batch_size, self.seed = int(seed_base), int(points), int(batch_size), int(seed)
        self.num_workers, self.jobs, self.cache_dir = int(num_workers), int(jobs), Path(cache_dir)
        if self.poses < 1 or not self.views:
            raise GraspkitError("data.poses must be at least 1 and data.views name a view")
        self.inputs = None

    def tool_names(self) -> list[str]:
        from sim.tools import FILES

        if not self.tools_dir.is_dir():
            raise GraspkitError(f"tools folder not found: {self.tools_dir}")
        found = sorted(p.name for p in self.tools_dir.iterdir() if p.is_dir() and any((p / f).exists() for f in FILES))
        names = found if self.tools is None else self.tools
        unknown = sorted(set(names) - set(found))
        if unknown or not names:
            raise GraspkitError(f"data.tools: unknown tool(s) {', '.join(unknown) or '(none named)'} in {self.tools_dir} "
                                f"(tools: {', '.join(found)})")
        return list(names)

    def _cache(self, name: str) -> Path:
        digest = hashlib.sha1()
        for f in sorted((self.tools_dir / name).iterdir()):
            if f.is_file():
                digest.update(f.name.encode() + f.read_bytes())
        key = json.dumps({"v": DATA_VERSION, "poses": self.poses, "views": self.views, "protocol": self.protocol,
                          "seed_base": self.seed_base, "tool": digest.hexdigest()}, sort_keys=True)
        return self.cache_dir / f"{name}_{hashlib.sha1(key.encode()).hexdigest()[:16]}.npz"

    def setup(self, stage: str | None = None) -> None:
        if self.inputs is not None:
            return
        from joblib import Parallel, delayed
        from tqdm.auto import tqdm

        names = self.tool_names()
        seeds = [self.seed_base + k for k in range(self.poses)]
        jobs = [delayed(_render_tool)(str(self.tools_dir), n, self.protocol, seeds, self.views, str(self._cache(n)))
                for n in names]
        files = list(tqdm(Parallel(n_jobs=self.jobs, return_as="generator")(jobs), total=len(jobs), unit="tool",
                          desc="tool views (physics poses, rendered)", disable=None))
        xs, ys, groups, views = [], [], [], []
        self.unseen_tools = []  # tools no camera saw above the table cut in any pose
        for n, f in zip(names, files):
            with np.load(f) as z:
                if not len(z["lengths"]):
                    self.unseen_tools.append(n)
                    continue
                cuts = np.cumsum(z["lengths"])[:-1]
                xs += np.split(z["features"], cuts)
                ys += np.split(z["labels"].astype(np.int64), cuts)
                groups += [n] * len(z["lengths"])
                views += z["views"].tolist()
        if not xs:
            raise GraspkitError(f"{self.tools_dir}: no tool was in view")
        self.inputs = np.empty(len(xs), dtype=object)
        self.inputs[:] = xs
        self.targets = np.empty(len(ys), dtype=object)
        self.targets[:] = ys
        self.groups, self.view_names = np.array(groups), np.array(views)

    def encode(self, x) -> torch.Tensor:
        return torch.from_numpy(padded([np.asarray(c, np.float32) for c in x]) if len(x) else
                                np.zeros((0, 1, CHANNELS + 1), np.float32))

    def set_fold(self, x, y, extra_inputs=()) -> None:
        self.train_set = Views(list(x), list(y))

    def collate(self, idx) -> tuple:
        """`points` points of each cloud (with replacement where it has fewer), its frame flipped along
        and across at random; the global torch stream draws both (resume replays it)."""
        xs, ys = [], []
        for i in idx:
            x, y = self.train_set.x[i], self.train_set.y[i]
            pick = torch.randint(len(x), (self.points,)).numpy() if len(x) < self.points else \
                torch.randperm(len(x))[:self.points].numpy()
            along, across = (torch.rand(2) < 0.5).tolist()
            xs.append(flip(x[pick], along, across))
            ys.append(y[pick])
        return torch.from_numpy(padded(xs)), torch.from_numpy(np.stack(ys))

    def model_kwargs(self) -> dict:
        return {"channels": CHANNELS}

    def train_dataloader(self):
        return shuffled_loader(self.train_set, self.batch_size, self.seed, num_workers=self.num_workers,
                               collate_fn=self.collate)

    def val_dataloader(self):
        return []

    def export_metadata(self, folder) -> dict:
        return {"kind": self.kind, "regions": list(REGIONS)}

    def card(self) -> dict:
        """What the export's model.json says of its data."""
        labels = np.concatenate(list(self.targets))
        return {"tools": sorted(set(self.groups.tolist())), "views": int(len(self.inputs)), "poses_per_tool": self.poses,
                "cameras": self.views, "points": int(len(labels)), "never_in_view": self.unseen_tools,
                "region_shares": {r: round(float((labels == k).mean()), 4) for k, r in enumerate(REGIONS)},
                "pose_seeds": [self.seed_base, self.seed_base + self.poses - 1]}
