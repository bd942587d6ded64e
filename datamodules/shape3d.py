"""LightningDataModule for 3D grasp typing: labelled YCB meshes -> rendered multi-view
captures -> registered, segmented object clouds in the table frame (cached on disk, keyed by
every setting that changes them) -> inputs for eigenshapes (clouds) and PointNet (tensors)."""

from __future__ import annotations

import csv
import hashlib
import json
from dataclasses import asdict
from pathlib import Path

import lightning as L
import numpy as np
import torch
from torch.utils.data import TensorDataset
from tqdm.auto import tqdm

from datamodules.preprocessing import encode_clouds
from datamodules.sampling import shuffled_loader
from perception.cache import cached_file
from perception.errors import GraspkitError
from perception.cloud_segmentation import SegmentationConfig
from perception.reconstruction import reconstruct
from perception.registration import RegistrationConfig
from perception.render import CaptureConfig, load_mesh


# Part of every cache key: bump when the rendering / reconstruction code changes its output.
PIPELINE_VERSION = 3  # 3: textures without float-jitter noise (perception.render._value_noise)


def read_grasp_types(path: Path) -> dict[str, str]:
    if not Path(path).is_file():
        raise GraspkitError(f"grasp-type labels not found: {path}")
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    if not rows or not {"object", "grasp_type"} <= set(rows[0]):
        raise GraspkitError(f"{path}: needs columns object,grasp_type")
    return {r["object"]: r["grasp_type"] for r in rows if r["grasp_type"]}


class Shape3DDataModule(L.LightningDataModule):
    def __init__(self, mesh_dir: str, labels: str, capture: dict | None = None, registration: dict | None = None,
                 segmentation: dict | None = None, captures_per_object: int = 2, objects: list[str] | None = None,
                 n_points: int = 512, keep_scale: bool = False, point_scale: float | None = None, cache_dir: str = ".cache/shape3d",
                 batch_size: int = 32, seed: int = 0, name: str = "ycb_rendered", num_workers: int = 0):
        super().__init__()
        self.mesh_dir, self.labels_path = Path(mesh_dir), Path(labels)
        self.capture = CaptureConfig(**(capture or {}))
        self.registration = RegistrationConfig(**(registration or {}))
        self.segmentation = SegmentationConfig(**(segmentation or {}))
        self.captures_per_object, self.objects = int(captures_per_object), objects
        self.n_points, self.keep_scale = int(n_points), bool(keep_scale)
        self.point_scale = None if point_scale is None else float(point_scale)
        self.cache_dir, self.batch_size, self.seed, self.name = Path(cache_dir), batch_size, seed, name
        self.num_workers = num_workers
        self.inputs = None

    def _key(self, obj: str, k: int, mesh_sha1: str) -> str:
        # the mesh's bytes are part of the key: another mesh under the same name is another capture
        blob = json.dumps([PIPELINE_VERSION, obj, mesh_sha1, k, self.seed, asdict(self.capture), asdict(self.registration), asdict(self.segmentation)],
                          sort_keys=True)
        return hashlib.sha1(blob.encode()).hexdigest()[:16]

    def setup(self, stage: str | None = None) -> None:
        if self.inputs is not None:
            return
        types = read_grasp_types(self.labels_path)
        names = sorted(self.objects) if self.objects else sorted(types)
        unknown = [o for o in names if o not in types]
        if unknown:
            raise GraspkitError(f"objects without a grasp-type label: {unknown[:5]}")
        self.label_names = sorted(set(types[o] for o in names))
        self.cache_dir.mkdir(parents=True, exist_ok=True)
        clouds, labels, groups, captures, rot, trans = [], [], [], [], [], []
        self.failed = []
        jobs = [(o, k) for o in names for k in range(self.captures_per_object)]
        digests = {}
        for obj in names:
            mesh_path = self.mesh_dir / f"{obj}.ply"
            if not mesh_path.is_file():
                raise GraspkitError(f"mesh not found: {mesh_path} (data.mesh_dir={self.mesh_dir})")
            digests[obj] = hashlib.sha1(mesh_path.read_bytes()).hexdigest()
        paths = {(obj, k): self.cache_dir / f"{obj}_{self._key(obj, k, digests[obj])}.npz" for obj, k in jobs}

        def write(obj: str, k: int):
            def capture(tmp: Path) -> None:
                mesh = load_mesh(self.mesh_dir / f"{obj}.ply")  # a bad mesh is an input error, not a capture outcome
                try:
                    result = reconstruct(mesh, self.capture, self.registration,
                                         self.segmentation, seed=self.seed * 1000 + k + 17 * names.index(obj))
                except GraspkitError as exc:
                    # a capture whose views cannot be registered is a real outcome of the
                    # pipeline: recorded (and cached) as failed, reported, not trained on
                    result = {"failed": np.array(str(exc))}
                np.savez_compressed(tmp, **result)
            return capture

        # Parallel runs (sweeps, test workers) share the cache: each entry is built by one
        # process (perception/cache.py); entries another process is building are waited for last.
        waiting = [job for job in tqdm(jobs, desc=f"captures ({self.capture.sweep_deg:g} deg, {self.capture.n_views} views)",
                                       unit="capture", disable=None)
                   if cached_file(paths[job], write(*job), blocking=False) is None]
        for job in waiting:
            cached_file(paths[job], write(*job))
        for obj, k in jobs:
            path = paths[obj, k]
            with np.load(path, allow_pickle=False) as data:
                if "failed" in data.files:
                    self.failed.append(f"{obj}#{k}: {data['failed']}")
                    continue
                clouds.append(data["points"])
                rot.append(data["rot_err_deg"])
                trans.append(data["trans_err_mm"])
            labels.append(self.label_names.index(types[obj]))
            groups.append(obj)
            captures.append(k)
        if len(clouds) < 2:
            raise GraspkitError(f"only {len(clouds)} captures could be reconstructed: {self.failed[:3]}")
        self.inputs = np.empty(len(clouds), dtype=object)
        self.inputs[:] = clouds
        self.labels, self.groups, self.capture_index = np.array(labels), np.array(groups), np.array(captures)
        self.rot_err_deg, self.trans_err_mm = np.concatenate(rot), np.concatenate(trans)

    def encode(self, clouds, pool: int = 1) -> torch.Tensor:
        """(N, pool * n_points, 3): deterministic samples for evaluation (pool 1) or a larger
        pool that training subsamples every step (pool 2)."""
        return torch.from_numpy(encode_clouds(clouds, pool * self.n_points, self.point_scale, self.seed))

    def set_fold(self, clouds, labels, extra_inputs=()) -> None:
        self.train_set = TensorDataset(self.encode(clouds, pool=2), torch.as_tensor(np.asarray(labels), dtype=torch.long))

    def model_kwargs(self) -> dict:
        return {"num_classes": len(self.label_names)}

    def train_dataloader(self):
        return shuffled_loader(self.train_set, self.batch_size, self.seed, num_workers=self.num_workers, drop_last=len(self.train_set) > self.batch_size)

    def val_dataloader(self):
        return []
