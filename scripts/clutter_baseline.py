"""Instance scores (evaluation/instances.py) of depth-segmentation settings on rendered
cluttered tables (perception/clutter.py), averaged over scenes:

    python scripts/clutter_baseline.py 10 train "" "workspace=True,split=watershed,crease_deg=90.0"

Arguments: the number of scenes (seeds 0..N-1), the meshes (train or test: perception.clutter.
mesh_split; settings are chosen on train), then one row per comma-separated list of
DepthSegmenter settings ("" = the defaults).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from evaluation.instances import average, score  # noqa: E402
from perception.clutter import load_meshes, mesh_split, render_clutter  # noqa: E402
from perception.segmentation import DepthSegmenter  # noqa: E402


def settings(spec: str) -> dict:
    out = {}
    for item in filter(None, spec.split(",")):
        key, value = item.split("=")
        if value in ("True", "False"):
            out[key] = value == "True"
        elif key == "split":
            out[key] = value
        else:
            out[key] = int(value) if value.isdigit() else float(value)
    return out


def main() -> None:
    n, which, specs = int(sys.argv[1]), sys.argv[2], sys.argv[3:] or [""]
    meshes = load_meshes(sorted((ROOT / "data" / "ycb_meshes").glob("*.ply")))
    meshes = {k: meshes[k] for k in mesh_split(meshes)[which]}
    scenes = [render_clutter(meshes, seed=s) for s in range(n)]
    for spec in specs:
        seg, t = DepthSegmenter(**settings(spec)), time.perf_counter()
        a = average([score([i.mask for i in seg(sc.rgb, sc.depth, sc.K).instances], sc.labels) for sc in scenes])
        ms = 1000 * (time.perf_counter() - t) / n
        print(f"{spec or '(defaults)'}: overlap F {a['overlap_f']:.3f} (P {a['overlap_p']:.3f}, R {a['overlap_r']:.3f}), "
              f"boundary F {a['boundary_f']:.3f}, IoU>=0.75 {a['iou75']:.3f}, spurious {a['spurious']:.2f}/scene, {ms:.0f} ms/scene")


if __name__ == "__main__":
    main()
