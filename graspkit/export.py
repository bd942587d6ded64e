"""Deployable exports: a folder with model.json (task, model, labels, preprocessing, versions)
beside the artifacts — ONNX for nets, skops for scikit-learn models (never a bare pickle).
graspkit.training.fit_and_export writes them; the model spec (graspkit.model_factory) writes the artifact.

Exports are written to a temporary sibling folder and renamed into place, so a failed export
leaves no half-written folder behind.
"""

from __future__ import annotations

import json
import platform
import shutil
from contextlib import contextmanager
from pathlib import Path

from graspkit.errors import GraspkitError
from graspkit.onnx_io import ONNX_FILE, onnx_session, save_onnx  # noqa: F401  (the export API)

FORMAT_VERSION = 1
SKOPS_FILE, INT8_FILE, META_FILE = "model.skops", "model.int8.onnx", "model.json"


def versions() -> dict:
    from graspkit.environment import installed

    out = {"python": platform.python_version(), "graspkit": "0.1.0"}
    for pkg in ("torch", "lightning", "scikit-learn", "skops", "onnx", "onnxruntime", "numpy"):
        if installed(pkg) is not None:
            out[pkg] = installed(pkg)
    return out


@contextmanager
def staged_dir(target: Path):
    """Yield a temporary folder; on success it replaces `target`, on failure it is removed."""
    target = Path(target)
    tmp = target.with_name(target.name + ".partial")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    shutil.rmtree(target, ignore_errors=True)
    tmp.rename(target)


def write_meta(folder: Path, meta: dict) -> None:
    meta = {"format_version": FORMAT_VERSION, "versions": versions(), **meta}
    (folder / META_FILE).write_text(json.dumps(meta, indent=2, ensure_ascii=False) + "\n")


def read_meta(folder: Path) -> dict:
    folder = Path(folder)
    if not folder.is_dir():
        raise GraspkitError(f"export folder not found: {folder}")
    path = folder / META_FILE
    if not path.is_file():
        raise GraspkitError(f"{folder} is not a graspkit export (no {META_FILE})")
    try:
        meta = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise GraspkitError(f"{path} is corrupt: {exc}") from None
    if not isinstance(meta, dict) or "task" not in meta or "artifact" not in meta:
        raise GraspkitError(f"{path} is not a graspkit model description (missing task/artifact)")
    return meta


# ----------------------------------------------------------------------------- scikit-learn
def trusted_types(task: str) -> list[str]:
    """Types beyond skops' defaults (scikit-learn, NumPy) that a `task` export may contain: the
    task's estimators and the few library types they hold (its TaskSpec). Anything else is refused."""
    from graspkit.registry import trusted_types as declared

    return declared(task)


def check_task(meta: dict, folder: Path, task: str) -> None:
    """Refuse an export written by another task (legacy names of `task` are accepted)."""
    from graspkit.registry import get

    if meta["task"] != task and get(meta["task"]).name != task:
        raise GraspkitError(f"{folder} is a '{meta['task']}' export, not a {task} export")


def skops_io():
    """skops.io, imported without torch where torch is not loaded yet. Building its trusted-type
    list walks every scikit-learn package, `externals.array_api_compat.torch` among them, which
    imports torch (1.5 s of a 2.6 s import, measured) for nothing; while torch cannot be found,
    pkgutil skips that package (it ignores a package's ImportError)."""
    import sys

    if "skops.io" in sys.modules or "torch" in sys.modules:
        import skops.io as sio

        return sio

    class NoTorch:  # a meta-path finder that refuses torch while skops imports
        @staticmethod
        def find_spec(name, path=None, target=None):
            if name == "torch" or name.startswith("torch."):
                raise ImportError(f"{name} is not imported while skops loads")
            return None

    sys.meta_path.insert(0, NoTorch)
    try:
        import skops.io as sio
    finally:
        sys.meta_path.remove(NoTorch)
    return sio


def save_estimator(estimator, folder: Path) -> str:
    sio = skops_io()

    sio.dump(estimator, folder / SKOPS_FILE)
    return SKOPS_FILE


def load_estimator(folder: Path, artifact: str, task: str):
    sio = skops_io()

    path = Path(folder) / artifact
    if not path.is_file():
        raise GraspkitError(f"export is missing {artifact}")
    try:
        untrusted = sio.get_untrusted_types(file=path)
    except Exception as exc:
        raise GraspkitError(f"{path} is not a readable skops file ({type(exc).__name__})") from None
    refused = sorted(set(untrusted) - set(trusted_types(task)))
    if refused:
        raise GraspkitError(f"{path} contains types graspkit does not trust: {', '.join(refused[:5])}")
    try:
        return sio.load(path, trusted=untrusted)
    except Exception as exc:
        raise GraspkitError(f"{path} could not be loaded: {type(exc).__name__}: {exc}") from None


# ----------------------------------------------------------------------------- ONNX
def quantize_mode(cfg) -> str | None:
    """The export's precision: export.quantize of a train.py config, else the model config's
    `quantize` (its default, set from docs/experiments/quantization.md); None (fp32) or 'int8'.
    export.quantize=fp32 exports fp32 whatever the model's default; export=false: None."""
    from graspkit.quantize import check_mode

    export = cfg.get("export", True)
    if not hasattr(export, "get"):
        return None
    mode = export.get("quantize")
    return check_mode(mode if mode is not None else (cfg.get("model") or {}).get("quantize"))


def add_int8(folder: Path, calibration) -> dict:
    """Quantize an ONNX export in place (static INT8, calibrated on the encoded `calibration`
    inputs): model.int8.onnx becomes the served artifact, model.onnx stays. Returns model.json."""
    from graspkit.quantize import quantize_onnx

    folder = Path(folder)
    meta = read_meta(folder)
    if meta.get("format") != "onnx":
        raise GraspkitError(f"{folder} is a {meta.get('format')} export; INT8 quantization applies to ONNX exports")
    fp32 = meta.get("fp32_artifact", meta["artifact"])
    meta.update(artifact=INT8_FILE, fp32_artifact=fp32, quantization=quantize_onnx(folder / fp32, folder / INT8_FILE, calibration))
    (folder / META_FILE).write_text(json.dumps(meta, indent=2, ensure_ascii=False) + "\n")
    return meta


def open_export(folder: Path, task: str) -> tuple[dict, object, object]:
    """(model.json, ONNX Runtime session or None, scikit-learn estimator or None) of an export,
    refusing one written by another task."""
    folder = Path(folder)
    meta = read_meta(folder)
    check_task(meta, folder, task)
    if meta.get("format") == "onnx":
        return meta, onnx_session(folder, meta["artifact"]), None
    return meta, None, load_estimator(folder, meta["artifact"], task)
