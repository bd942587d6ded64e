"""Predict with an exported model (logs/.../export), without the training code's data
(`graspkit predict ...` from any folder, or `python predict.py ...` in the repository).

    text:    python predict.py EXPORT_DIR --text "a small hand tool with a blade" [--json]
             python predict.py EXPORT_DIR --object iron [--sense iron.n.04] [--json]
             python predict.py EXPORT_DIR --object "iron (for clothes)"
    scene:   python predict.py EXPORT_DIR --image scene.jpg [--out DIR] [--camera camera.json] [--json]
             python predict.py EXPORT_DIR --image capture.npz ...   (RGB-D: rgb, depth, K)
    purpose: python predict.py EXPORT_DIR --image tool.jpg [--out DIR] [--json]
    shape3d: python predict.py EXPORT_DIR --mesh obj.ply | --rgbd capture.npz | --points cloud.ply [--out DIR] [--json]
    grasp2d: python predict.py EXPORT_DIR --image rgb.png [--depth d.png|d.npy] [--camera camera.json] [--top-k 5] [--out DIR]
    grasp6d: python predict.py EXPORT_DIR --depth view.npz | --depth d.npy --camera camera.json [--top-k 5] [--out DIR]

Many inputs in one process, JSON Lines out (one record per input, in input order; a bad item
gives {"input": ..., "error": ...}, the rest go on, and the exit code is 1 if any failed):
    python predict.py EXPORT_DIR --text-file descriptions.txt | --objects-file names.txt
    python predict.py EXPORT_DIR --images a.jpg b.jpg folder/ "shots/*.png"
    python predict.py EXPORT_DIR --rgbd a.npz b.npz | --mesh ... | --points ...

A camera file is JSON: {"K": 3x3, "T_base_camera": 4x4, "table_depth": metres (optional)};
grasp6d's: {"K": 3x3, "T_world_camera": 4x4}, the world's z up from the table top, the 0.30 m
workspace centred on its origin.
With an RGB-D capture and no camera file, poses are in the camera frame (T = identity).
The tasks and the inputs each accepts come from graspkit.registry; the work is done by the
task's predictor (graspkit.load_export), which this command only wraps.
"""

from __future__ import annotations

import argparse
import glob
import json
import sys
from pathlib import Path

from graspkit.errors import GraspkitError, OneLineArgumentParser, run_cli
from graspkit.registry import INPUT_KINDS, tasks

MULTI = ("rgbd", "mesh", "points")  # input kinds that take several paths
BATCH = {"text_file": "text", "objects_file": "object", "images": "image"}  # batch flag -> input kind
IMAGE_SUFFIXES = {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".npz"}


def parse_args(argv=None, prog: str | None = None):
    p = OneLineArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("export_dir", help="an export folder written by train.py (…/export)")
    src = p.add_mutually_exclusive_group()
    for kind, help_text in INPUT_KINDS.items():
        if kind == "depth":  # also grasp2d's option beside --image: added below
            continue
        owners = [t.name for t in tasks().values() if kind in t.inputs]
        src.add_argument(f"--{kind}", nargs="+" if kind in MULTI else None,
                         help=f"{' / '.join(owners)} task: {help_text}" + (" (one or more)" if kind in MULTI else ""))
    src.add_argument("--text-file", help="text task: a file of descriptions, one per line (JSON Lines out)")
    src.add_argument("--objects-file", help="text task: a file of object names, one per line (JSON Lines out)")
    src.add_argument("--images", nargs="+", help="image files, folders or globs (JSON Lines out)")
    p.add_argument("--sense", help="text task, --object: the WordNet sense to use, e.g. iron.n.04")
    p.add_argument("--camera", help="scene task: camera JSON (K, T_base_camera, table_depth) for robot-frame poses")
    p.add_argument("--depth", help="grasp6d task: " + INPUT_KINDS["depth"] + "; grasp2d task, --image: its depth "
                   "image (.png uint16 millimetres or .npy metres)")
    p.add_argument("--top-k", type=int, default=None, help="grasp2d, grasp6d tasks: how many grasps to list (default: the export's)")
    p.add_argument("--out", help="write pictures (and maps) into this folder")
    p.add_argument("--json", action="store_true", help="print JSON")
    return p.parse_args(argv)


def read_lines(path: str) -> list[str]:
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise GraspkitError(f"input file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise GraspkitError(f"cannot read {path} as UTF-8 text ({type(exc).__name__})") from None
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    if not lines:
        raise GraspkitError(f"{path} has no inputs (one per line)")
    return lines


def expand_images(items: list[str]) -> list[str]:
    """Files as given, folders as their image files (sorted), globs as their matches (sorted);
    a path that matches nothing stays, so it gets its own error record."""
    out = []
    for item in items:
        p = Path(item)
        if p.is_dir():
            out += sorted(str(f) for f in p.iterdir() if f.suffix.lower() in IMAGE_SUFFIXES)
        elif any(c in item for c in "*?[") and not p.exists():
            out += sorted(glob.glob(item)) or [item]
        else:
            out.append(item)
    return out


def inputs(args) -> tuple[str, list[str], bool]:
    """(input kind, values, batch mode)."""
    for flag, kind in BATCH.items():
        value = getattr(args, flag)
        if value is not None:
            return kind, (expand_images(value) if flag == "images" else read_lines(value)), True
    kind = next((k for k in INPUT_KINDS if k != "depth" and getattr(args, k) is not None), None)
    if kind is None:
        if args.depth is None:
            raise GraspkitError("give an input: one of " + ", ".join(f"--{k}" for k in INPUT_KINDS)
                                + ", --text-file, --objects-file or --images")
        return "depth", [args.depth], False
    value = getattr(args, kind)
    if kind in MULTI:
        return kind, value, len(value) > 1
    return kind, [value], False


def error_text(exc: Exception) -> str:
    return str(exc) if isinstance(exc, GraspkitError) else f"{type(exc).__name__}: {exc}"


def main(argv=None, prog: str | None = None, emit=None):
    """The command; `emit(line)` receives what it prints (default: standard output)."""
    emit = emit or (lambda line: print(line, flush=True))
    args = parse_args(argv, prog)
    from graspkit import registry
    from graspkit.export import read_meta
    from graspkit.results import public

    meta = read_meta(args.export_dir)
    spec = registry.get(meta["task"])
    kind, values, batch = inputs(args)
    if kind not in spec.inputs:
        owners = [t.name for t in tasks().values() if kind in t.inputs]
        raise GraspkitError(f"{args.export_dir} is a '{meta['task']}' export; --{kind} needs a "
                            f"{' or '.join(repr(t) for t in owners)} export")
    if args.sense and kind != "object":
        raise GraspkitError("--sense goes with --object")
    takes_depth = "depth" in spec.options or "depth" in spec.inputs
    if args.top_k is not None and not takes_depth:
        raise GraspkitError(f"--top-k goes with a grasp2d or grasp6d export, not a '{meta['task']}' export")
    if kind != "depth" and args.depth is not None and "depth" not in spec.options:
        raise GraspkitError(f"--depth goes with a grasp2d export's --image, not a '{meta['task']}' export")
    if args.top_k is not None and args.top_k < 1:
        raise GraspkitError("--top-k must be at least 1")
    predictor = spec.load_predictor(args.export_dir)
    options = {"camera": args.camera, "sense": args.sense, "depth": None if kind == "depth" else args.depth,
               "top_k": args.top_k}

    def stem(value: str, i: int) -> str:
        return Path(value).stem if kind not in ("text", "object") else f"input_{i}" if batch else "input"

    if not batch:
        result = predictor.predict_input(kind, values[0], options)
        if args.out:
            predictor.save(result, Path(args.out), stem(values[0], 0))
        emit(json.dumps(public(result), ensure_ascii=False) if args.json else predictor.describe(result))
        return public(result)

    failed = 0
    for i, value in enumerate(values):
        try:
            result = predictor.predict_input(kind, value, options)
            if args.out:
                predictor.save(result, Path(args.out), stem(value, i))
            record = {"input": value, "result": public(result)}
        except Exception as exc:  # one bad item is its own record; the rest go on
            failed += 1
            record = {"input": value, "error": error_text(exc)}
        emit(json.dumps(record, ensure_ascii=False))
    if failed:
        print(f"error: {failed} of {len(values)} inputs failed (their records hold the reasons)", file=sys.stderr)
        sys.exit(1)
    return None


if __name__ == "__main__":
    run_cli(main)
