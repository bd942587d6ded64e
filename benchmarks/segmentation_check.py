"""The configured depth segmenter (conf/task/scene.yaml) on 10 real `rgbd_tabletop` captures, 8
calibrated and 8 randomized 8-object renders of the train meshes: ms per capture and per stage,
and whether the labels equal those a reference tree saved (a speed change's check):

    OMP_NUM_THREADS=1 python benchmarks/segmentation_check.py save /tmp/labels.npz      # in the old tree
    OMP_NUM_THREADS=1 python benchmarks/segmentation_check.py compare /tmp/labels.npz   # in this one

The tree it measures is the working directory's (run it from an old checkout for the before figure).
"""

from __future__ import annotations

import glob
import sys
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path.cwd()
sys.path.insert(0, str(ROOT))

from perception.clutter import ClutterConfig, RandomizeConfig, load_meshes, mesh_split, render_clutter  # noqa: E402
from perception.segmentation import DepthSegmenter  # noqa: E402


def inputs() -> list[tuple]:
    cfg = yaml.safe_load((ROOT / "conf" / "task" / "scene.yaml").read_text())["runner"]["segmentation"]
    data = cfg["learned"]["data"]
    caps = [np.load(p) for p in sorted(glob.glob(str(ROOT / "data" / "rgbd_tabletop" / "*.npz")))]
    meshes = load_meshes(sorted((ROOT / "data" / "ycb_meshes").glob("*.ply")))
    train = {k: meshes[k] for k in mesh_split(meshes)["train"]}
    eight = ClutterConfig(min_objects=8, max_objects=8)
    randomized = ClutterConfig(min_objects=8, max_objects=8, randomize=RandomizeConfig(
        sensors=tuple(data["sensors"]), distractors=tuple(data["distractors"])))
    out = [("real", c["rgb"], c["depth"], c["K"]) for c in caps]
    out += [("clutter", s.rgb, s.depth, s.K) for s in (render_clutter(train, eight, seed=2000 + k) for k in range(8))]
    out += [("randomized", s.rgb, s.depth, s.K) for s in (render_clutter(train, randomized, seed=3000 + k) for k in range(8))]
    return out


def main() -> None:
    if len(sys.argv) != 3 or sys.argv[1] not in ("save", "compare"):
        sys.exit("usage: segmentation_check.py save|compare LABELS.npz")
    cfg = yaml.safe_load((ROOT / "conf" / "task" / "scene.yaml").read_text())["runner"]["segmentation"]
    seg = DepthSegmenter(**{**cfg["depth"], "seed": 0})
    rows, labels = [], []
    for kind, rgb, depth, K in inputs():
        seg(rgb, depth, K)  # warm
        for _ in range(3):
            started = time.perf_counter()
            result = seg(rgb, depth, K)
            rows.append((kind, 1000 * (time.perf_counter() - started), result.timings))
        lab = np.zeros(depth.shape, np.int32)
        for i, inst in enumerate(result.instances, 1):
            lab[inst.mask] = i
        labels.append(lab)
    sys.path.append(str(Path(__file__).resolve().parent))  # after the measured tree's packages
    from common import reference_line

    print(reference_line())
    kinds = list(dict.fromkeys(r[0] for r in rows))
    print("ms p50 per capture: " + ", ".join(f"{k} {np.median([r[1] for r in rows if r[0] == k]):.1f}" for k in kinds))
    for stage in dict.fromkeys(s for r in rows for s in r[2]):
        print(f"  {stage}: " + ", ".join(f"{k} {np.median([r[2].get(stage, 0.0) for r in rows if r[0] == k]):.1f}"
                                          for k in kinds))
    path = Path(sys.argv[2])
    if sys.argv[1] == "save":
        np.savez_compressed(path, *labels)
        return
    with np.load(path) as ref:
        same = sum(bool(np.array_equal(ref[f"arr_{i}"], lab)) for i, lab in enumerate(labels))
    print(f"the same labels as {path} on {same} of {len(labels)} captures")


if __name__ == "__main__":
    main()
