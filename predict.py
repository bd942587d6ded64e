"""Predict with an exported model (logs/.../export), without the training code's data.

    text:    python predict.py EXPORT_DIR --text "a small hand tool with a blade" [--json]
             python predict.py EXPORT_DIR --object stapler [--json]
    scene:   python predict.py EXPORT_DIR --image scene.jpg [--out DIR] [--camera camera.json] [--json]
             python predict.py EXPORT_DIR --image capture.npz ...   (RGB-D: rgb, depth, K)
    purpose: python predict.py EXPORT_DIR --image tool.jpg [--out DIR] [--json]
    shape3d: python predict.py EXPORT_DIR --mesh obj.ply | --rgbd capture.npz | --points cloud.ply [--out DIR] [--json]

A camera file is JSON: {"K": 3x3, "T_base_camera": 4x4, "table_depth": metres (optional)}.
With an RGB-D capture and no camera file, poses are in the camera frame (T = identity).
The tasks and the inputs each accepts come from graspkit.registry; the work is done by the
task's predictor (graspkit.load_export), which this script only wraps.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from graspkit.errors import GraspkitError, OneLineArgumentParser, run_cli
from graspkit.registry import INPUT_KINDS, tasks


def parse_args(argv=None):
    p = OneLineArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("export_dir", help="an export folder written by train.py (…/export)")
    src = p.add_mutually_exclusive_group(required=True)
    for kind, help_text in INPUT_KINDS.items():
        owners = [t.name for t in tasks().values() if kind in t.inputs]
        src.add_argument(f"--{kind}", help=f"{' / '.join(owners)} task: {help_text}")
    p.add_argument("--camera", help="scene task: camera JSON (K, T_base_camera, table_depth) for robot-frame poses")
    p.add_argument("--out", help="write pictures (and maps) into this folder")
    p.add_argument("--json", action="store_true", help="print JSON")
    return p.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    from graspkit import registry
    from graspkit.export import read_meta
    from graspkit.results import public

    meta = read_meta(args.export_dir)
    spec = registry.get(meta["task"])
    kind = next(k for k in INPUT_KINDS if getattr(args, k) is not None)
    if kind not in spec.inputs:
        owners = [t.name for t in tasks().values() if kind in t.inputs]
        raise GraspkitError(f"{args.export_dir} is a '{meta['task']}' export; --{kind} needs a "
                            f"{' or '.join(repr(t) for t in owners)} export")
    value = getattr(args, kind)
    predictor = spec.load_predictor(args.export_dir)
    result = predictor.predict_input(kind, value, {"camera": args.camera})
    if args.out:
        predictor.save(result, Path(args.out), Path(value).stem if kind not in ("text", "object") else "input")
    if args.json:
        print(json.dumps(public(result), ensure_ascii=False))
    else:
        print(predictor.describe(result))
    return public(result)


if __name__ == "__main__":
    run_cli(main)
