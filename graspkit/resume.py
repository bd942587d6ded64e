"""Kill-and-resume: what a run keeps on disk so `train.py resume=true hydra.run.dir=DIR` picks
up where a killed run stopped and ends with the metrics an uninterrupted run would give.

- `ProtocolState`: every finished split's out-of-fold predictions (`protocol_state/split_NNN.npz`,
  written atomically); the split being trained keeps `protocol_state/split_NNN/last.ckpt`.
- `RngState`: a Lightning callback that stores the global RNGs in every checkpoint and puts
  them back on resume, so resumed epochs draw the same augmentations and dropout masks; the
  batch order depends only on (seed, epoch) (`datamodules.sampling`).
"""

from __future__ import annotations

import random
import shutil
from pathlib import Path

import lightning as L
import numpy as np
import torch


def global_rank() -> int:
    """This process's rank: 0 unless Lightning (or a cluster launcher) started it as another rank."""
    from lightning.fabric.utilities.rank_zero import _get_rank

    return int(_get_rank() or 0)


class ProtocolState:
    def __init__(self, folder: Path, resume: bool, writer: bool = True, variants: tuple = ()):
        self.folder = Path(folder)
        self.writer = writer  # DDP ranks > 0 read the state but never write it
        # evaluate_variants: each split's predictions as each variant (int8, no_tta) go to a twin folder, <key>.<variant>
        self.variants = {v: ProtocolState(self.folder.with_name(f"{self.folder.name}.{v}"), resume, writer) for v in variants}
        if writer and not resume and self.folder.exists():
            shutil.rmtree(self.folder)  # a fresh run never mixes in another run's splits
        self.completed = self._scan() if resume else {}
        self.resumed_seconds = 0.0  # the saved splits' own fit-and-predict times, as they are read back
        self.untimed = 0  # saved splits from before their time was kept

    def _scan(self) -> dict[int, Path]:
        done = {}
        for path in self.folder.glob("split_*.npz"):
            try:
                done[int(path.stem.split("_")[1])] = path
            except ValueError:
                continue
        return done

    def load(self, k: int, test=None) -> dict | None:
        """The arrays saved for finished split `k` (None if it did not finish, or if its test
        set differs from `test`: then the protocol changed and the split is run again)."""
        path = self.completed.get(k)
        if path is None:
            return None
        with np.load(path, allow_pickle=False) as z:
            arrays = {key: z[key] for key in z.files}
        if test is not None and not np.array_equal(arrays.get("test"), np.asarray(test)):
            return None
        if "seconds" in arrays:
            self.resumed_seconds += float(arrays.pop("seconds"))
        else:
            self.untimed += 1
        return arrays

    def checkpoint_dir(self, k: int) -> Path:
        return self.folder / f"split_{k:03d}"

    def curve_dir(self, k: int) -> Path:
        """Where split k's training curve goes: <run>/curves/<protocol>/split_NNN/metrics.csv
        (kept after the run, unlike the split's checkpoint)."""
        return self.folder.parent.parent / "curves" / self.folder.name / f"split_{k:03d}"

    def save(self, k: int, **arrays) -> None:
        if not self.writer:
            return
        self.folder.mkdir(parents=True, exist_ok=True)
        tmp = self.folder / f".split_{k:03d}.tmp.npz"
        np.savez(tmp, **{key: np.asarray(v) for key, v in arrays.items()})
        tmp.replace(self.folder / f"split_{k:03d}.npz")
        shutil.rmtree(self.checkpoint_dir(k), ignore_errors=True)  # the split is done: its weights are not needed


def last_checkpoint(folder: Path | None) -> str | None:
    if folder is None:
        return None
    path = Path(folder) / "last.ckpt"
    return str(path) if path.is_file() else None


class RngState(L.Callback):
    """Global RNG states (dropout, augmentation) in every checkpoint, put back when a resumed
    fit restores it: before its first batch, as in the uninterrupted run. Batch order needs
    nothing here: datamodules shuffle by (seed, epoch) (datamodules/sampling.py)."""

    def state_dict(self) -> dict:
        return {  # plain tensors, ints and lists: checkpoints are loaded with weights_only=True
            "torch": torch.get_rng_state(),
            "numpy": _numpy_state(),
            "python": list(random.getstate()[1]),
            "python_gauss": random.getstate()[2],
        }

    def load_state_dict(self, state_dict: dict) -> None:
        torch.set_rng_state(state_dict["torch"])
        name, keys, pos, has_gauss, gauss = state_dict["numpy"]
        np.random.set_state((name, np.asarray(keys, dtype=np.uint32), pos, has_gauss, gauss))
        random.setstate((3, tuple(state_dict["python"]), state_dict["python_gauss"]))


def _numpy_state() -> list:
    name, keys, pos, has_gauss, gauss = np.random.get_state(legacy=True)
    return [name, keys.tolist(), int(pos), int(has_gauss), float(gauss)]
