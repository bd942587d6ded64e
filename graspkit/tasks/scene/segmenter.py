"""The scene task's learned segmentation variant (`segmentation.variant: learned`): trained on
randomized renders of the train meshes (datamodules/clutter_renders.py, models/instance_seg.py),
exported as ONNX beside its model card, run by perception/instance_seg.py.

A trained segmenter is a folder: segmenter.onnx, segmenter.json (inputs, stride, decode
settings, the data it saw) and segmenter.ckpt (the Lightning checkpoint). With
`segmentation.learned.path: null`, a scene run trains one, cached under `cache_dir` by its
settings (a second run with the same settings trains nothing), and a scene export carries it
in `segmenter/`."""

from __future__ import annotations

import functools
import hashlib
import json
from pathlib import Path

import numpy as np

from graspkit.errors import GraspkitError
from perception.cache import cache_lock

ONNX, CARD, CKPT = "segmenter.onnx", "segmenter.json", "segmenter.ckpt"
TRAINING_KEYS = ("module", "data", "max_epochs", "seed")


def _key(learned: dict) -> str:
    from datamodules.clutter_renders import DATA_VERSION

    key = {**{k: learned.get(k) for k in TRAINING_KEYS}, "data_version": DATA_VERSION}  # renders or encoding changed: train anew
    return hashlib.sha1(json.dumps(key, sort_keys=True, default=str)
                        .encode()).hexdigest()[:16]


def trained_segmenter(learned: dict) -> Path:
    """The folder of the segmenter `learned` describes: its `path`, or one trained with its
    settings (once; cached under `cache_dir`)."""
    if learned.get("path"):
        folder = Path(learned["path"])
        if not (folder / ONNX).is_file() or not (folder / CARD).is_file():
            raise GraspkitError(f"segmentation.learned.path {folder} holds no trained segmenter ({ONNX}, {CARD})")
        return folder
    for key in ("module", "data", "max_epochs"):
        if not learned.get(key):
            raise GraspkitError(f"segmentation.learned.{key} is missing (or set segmentation.learned.path)")
    folder = Path(learned.get("cache_dir") or ".cache/segmenter") / _key(learned)
    with cache_lock(folder):
        if not (folder / CARD).is_file():
            train(learned, folder)
    return folder


def train(learned: dict, folder: Path) -> Path:
    """Fit the segmenter on its renders and write the folder atomically."""
    import lightning as L
    import torch
    from hydra.utils import instantiate

    from graspkit import export as ex

    L.seed_everything(int(learned.get("seed", 0)), workers=True, verbose=False)
    data = instantiate(dict(learned["data"]))
    data.setup()
    from perception.instance_seg import INPUTS

    module = instantiate(dict(learned["module"]), in_channels=INPUTS[data.inputs])
    folder = Path(folder)
    with ex.staged_dir(folder) as tmp:
        trainer = make_trainer(learned, tmp)
        trainer.fit(module, datamodule=data)
        trainer.save_checkpoint(tmp / CKPT, weights_only=True)
        net = module.inference_module().eval()
        example = torch.from_numpy(data.val_x[:1].astype(np.float32))
        ex.save_onnx(net, example, tmp, "inputs", "maps", {"inputs": {0: "batch", 2: "height", 3: "width"},
                                                            "maps": {0: "batch", 2: "height", 3: "width"}})
        (tmp / ex.ONNX_FILE).rename(tmp / ONNX)
        val = {k: float(v) for k, v in trainer.callback_metrics.items() if k.startswith("val/")}
        card = {"kind": "instance_segmenter", "model": dict(learned["module"]), "max_epochs": int(learned["max_epochs"]),
                "inputs": data.inputs, "stride": data.stride, "decode": dict(learned.get("decode") or {}),
                "data": data.card(), "validation": val, "versions": ex.versions()}
        (tmp / CARD).write_text(json.dumps(card, indent=2, default=str) + "\n")
    return folder


# conf/trainer/default.yaml's device settings: a segmenter trained outside a composed run (an old config)
DEFAULT_TRAINER = {"_target_": "lightning.Trainer", "accelerator": "cpu", "devices": 1, "deterministic": True}


def make_trainer(learned: dict, root: Path):
    """The run's trainer config (`learned.trainer`, conf/trainer/: device, precision, strategy) with
    the segmenter's own epochs; no logger or checkpoints (the folder keeps the one checkpoint)."""
    from hydra.utils import instantiate

    from graspkit.resume import RngState

    cfg = dict(learned.get("trainer") or DEFAULT_TRAINER)
    cfg.update(max_epochs=int(learned["max_epochs"]), min_epochs=1, default_root_dir=str(root), logger=False,
               enable_checkpointing=False, enable_model_summary=False, num_sanity_val_steps=0,
               enable_progress_bar=bool(learned.get("progress", True)))
    cfg.pop("callbacks", None)
    return instantiate(cfg, callbacks=[RngState()])


def without_trainer(learned: dict) -> dict:
    """The learned block as an export stores it: its training's trainer settings are the run's, not the model's."""
    return {k: v for k, v in dict(learned or {}).items() if k != "trainer"}


@functools.lru_cache(maxsize=4)
def _session(path: str):
    from graspkit import export as ex

    return ex.onnx_session(Path(path).parent, Path(path).name)


def load_segmenter(folder: Path, decode: dict | None = None):
    """perception.instance_seg.LearnedSegmenter over the ONNX model in `folder` (one ONNX
    Runtime session per folder and process); `decode` overrides the card's decode settings."""
    from perception.instance_seg import LearnedSegmenter

    folder = Path(folder)
    try:
        card = json.loads((folder / CARD).read_text())
    except (OSError, ValueError) as exc:
        raise GraspkitError(f"{folder / CARD} could not be read: {exc}") from None
    session = _session(str(folder / ONNX))
    name = session.get_inputs()[0].name
    settings = {**card.get("decode", {}), **(decode or {})}
    try:
        return LearnedSegmenter(lambda x: session.run(None, {name: x})[0], card["inputs"], int(card["stride"]), settings)
    except (KeyError, TypeError) as exc:
        raise GraspkitError(f"{folder / CARD}: bad segmenter card ({exc})") from None
