"""Instance scores (evaluation/instances.py) of depth-segmentation settings on rendered
cluttered tables (perception/clutter.py), averaged over scenes:

    python scripts/clutter_baseline.py 10 train "" "workspace=True,split=watershed,crease_deg=90.0"
    python scripts/clutter_baseline.py 16 train-randomized "$B" "$B,contact_height=0.03"

Arguments: the number of scenes (seeds 0..N-1), the meshes (train or test: perception.clutter.
mesh_split; settings are chosen on train; `real`: the labelled real captures of rgbd_tabletop; `-randomized`: randomized renders with the training
sensors and distractors of conf/task/scene.yaml's segmenter data, never the held-out ones),
then one row per comma-separated list of DepthSegmenter settings ("" = the defaults), or
`learned:FOLDER[,decode_key=value...][,rules=True]` for a trained segmenter (graspkit.tasks.scene.segmenter;
rules=True: its objects through the configured table tests, as the scene task runs it).
`--list` after the rows prints, per scene with a failure, what the table plane fitted, the objects
missed (best IoU < 0.5), the robot and off-table parts kept, and the predictions that are a piece of
an object (under IoU 0.5 with it: the share of it they hold, their heights) (with `real`: per capture
the objects found, their sizes and the IoU):

    python scripts/clutter_baseline.py 48 train-randomized "$B" --list
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from graspkit.errors import GraspkitError, run_cli  # noqa: E402
from evaluation.instances import FAILURES, average, best_iou, failures, kept_kind, score  # noqa: E402
from perception.clutter import ClutterConfig, RandomizeConfig, load_meshes, mesh_split, render_clutter  # noqa: E402
from perception.segmentation import DepthSegmenter  # noqa: E402


def settings(spec: str) -> dict:
    out = {}
    for item in filter(None, spec.split(",")):
        key, eq, value = item.partition("=")
        if not eq or not key:
            raise GraspkitError(f"setting {item!r} is not key=value")
        if value in ("True", "False", "true", "false"):
            out[key] = value in ("True", "true")
        elif key == "split":
            out[key] = value
        else:
            try:
                out[key] = int(value) if value.isdigit() else float(value)
            except ValueError:
                raise GraspkitError(f"setting {key}={value!r} is not a number") from None
    return out


def segmenter(spec: str):
    """A DepthSegmenter with `spec`'s settings, or for `learned:FOLDER[,key=value...]` the trained
    segmenter with those decode settings (`rules=True`: its objects through the configured depth
    section's table tests, as the scene task runs it)."""
    if not spec.startswith("learned:"):
        try:
            return DepthSegmenter(**settings(spec))
        except TypeError as exc:
            raise GraspkitError(f"bad DepthSegmenter setting in {spec!r} ({exc})") from None
    import yaml

    from graspkit.tasks.scene.predictor import make_segmenter

    folder, _, rest = spec.removeprefix("learned:").partition(",")
    decode = settings(rest)
    rules = bool(decode.pop("rules", False))
    depth = yaml.safe_load((ROOT / "conf" / "task" / "scene.yaml").read_text())["runner"]["segmentation"]["depth"]
    learned = {"path": folder, "decode": decode, "workspace": rules}
    return make_segmenter({"variant": "learned", "learned": learned, "depth": {**depth, "seed": 0}}, True)


def main() -> None:
    args = sys.argv[1:]
    listing = "--list" in args
    args = [a for a in args if a != "--list"]
    if len(args) < 2 or not args[0].isdigit() or args[1].removesuffix("-randomized") not in ("train", "test", "real"):
        raise GraspkitError("usage: clutter_baseline.py N {train,test,real}[-randomized] [SETTINGS ...] [--list]")
    n, which, specs = int(args[0]), args[1], args[2:] or [""]
    which, randomized = which.removesuffix("-randomized"), which.endswith("-randomized")
    if which == "real":
        return real(specs, listing)
    meshes = load_meshes(sorted((ROOT / "data" / "ycb_meshes").glob("*.ply")))
    meshes = {k: meshes[k] for k in mesh_split(meshes)[which]}
    cfg = ClutterConfig()
    if randomized:
        import yaml

        data = yaml.safe_load((ROOT / "conf" / "task" / "scene.yaml").read_text())["runner"]["segmentation"]["learned"]["data"]
        cfg = ClutterConfig(randomize=RandomizeConfig(sensors=tuple(data["sensors"]), distractors=tuple(data["distractors"])))
    scenes = [render_clutter(meshes, cfg, seed=s) for s in range(n)]
    for spec in specs:
        seg = segmenter(spec)
        t = time.perf_counter()
        masks = [[i.mask for i in seg(sc.rgb, sc.depth, sc.K).instances] for sc in scenes]
        ms = 1000 * (time.perf_counter() - t) / n
        a = average([score(m, sc.labels) for m, sc in zip(masks, scenes)])
        f = [failures(m, sc.labels, sc.surface, sc.heights) for m, sc in zip(masks, scenes)]
        counts = ", ".join(f"{k} {sum(x[k] for x in f)}" for k in FAILURES)
        print(f"{spec or '(defaults)'}: overlap F {a['overlap_f']:.3f} (P {a['overlap_p']:.3f}, R {a['overlap_r']:.3f}), "
              f"boundary F {a['boundary_f']:.3f}, IoU>=0.75 {a['iou75']:.3f}, spurious {a['spurious']:.2f}/scene; "
              f"{counts}; {ms:.0f} ms/scene")
        if listing:
            rules = seg if isinstance(seg, DepthSegmenter) else DepthSegmenter(seed=0)  # a learned one: the default plane fit
            for seed, (m, sc) in enumerate(zip(masks, scenes)):
                line = explain(rules, m, sc)
                if line:
                    print(f"  seed {seed}: {line}")


def explain(rules: DepthSegmenter, masks: list, sc) -> str:
    """What went wrong in one scene ("" if nothing): the surface the table plane was fitted to
    (the render's per-pixel kind under most of the plane's inliers), the true objects without a
    prediction at IoU >= 0.5, and the predictions that are mostly robot or mostly beyond the table."""
    import numpy as np

    from perception.clutter import SURFACES
    from perception.geometry import backproject
    from perception.segmentation import fill_depth
    from perception.table_rules import heights

    names = {v: k for k, v in SURFACES.items()}
    depth = fill_depth(sc.depth, rules.fill_holes) if rules.fill_holes else sc.depth  # as the segmenter fits it
    points = backproject(depth, sc.K)
    height = heights(points, rules.table(points))
    with np.errstate(invalid="ignore"):
        inliers = np.abs(height) < rules.plane_distance
    fitted = names[int(np.argmax(np.bincount(sc.surface[inliers], minlength=len(SURFACES))))]
    out = [] if fitted == "table" else [f"plane fitted to the {fitted}"]
    missed = [f"{name} ({best_iou(masks, sc.labels == k):.2f})" for k, name in enumerate(sc.objects, start=1)
              if (sc.labels == k).any() and best_iou(masks, sc.labels == k) < 0.5]
    if missed:
        out.append("missed " + ", ".join(missed))
    for kind, label in (("robot", "robot"), ("off_table", "off-table")):
        kept = []
        for m in (m for m in masks if kept_kind(m, sc.surface) == kind):
            h = height[m][np.isfinite(height[m])]
            up = f", {100 * np.quantile(h, 0.01):.0f}-{100 * np.median(h):.0f} cm up" if h.size else ""
            border = m[0].any() or m[-1].any() or m[:, 0].any() or m[:, -1].any()
            kept.append(f"{int(m.sum())} px{up}{', at the border' if border else ''}")
        if kept:
            out.append(f"{label} kept: " + "; ".join(kept))
    pieces = []  # object pixels in a prediction that matches no object at IoU >= 0.5: a piece of one
    for m in (m for m in masks if kept_kind(m, sc.surface) is None and best_iou([m], sc.labels > 0) > 0):
        overlap = [int((m & (sc.labels == k)).sum()) for k in range(1, len(sc.objects) + 1)]
        k = int(np.argmax(overlap)) + 1
        if best_iou([m], sc.labels == k) < 0.5:
            h = height[m][np.isfinite(height[m])]
            up = f", {100 * np.quantile(h, 0.01):.0f}-{100 * np.median(h):.0f} cm up" if h.size else ""
            pieces.append(f"{overlap[k - 1] / (sc.labels == k).sum():.2f} of {sc.objects[k - 1]}{up}")
    if pieces:
        out.append("pieces: " + "; ".join(pieces))
    return "; ".join(out)


def real(specs: list[str], listing: bool = False) -> None:
    """The 10 labelled real captures of data/rgbd_tabletop (one object each): IoU of the best match,
    spurious objects; with `listing`, per capture the objects found, their sizes and the IoU."""
    import glob

    import numpy as np

    from graspkit.tasks.scene.clutter import tabletop_scores
    from perception.image_io import read_mask, read_rgbd

    folder = ROOT / "data" / "rgbd_tabletop"
    caps = [(Path(p).stem, read_rgbd(p), read_mask(folder / "masks" / f"{Path(p).stem}_mask.png"))
            for p in sorted(glob.glob(str(folder / "*.npz"))) if (folder / "masks" / f"{Path(p).stem}_mask.png").is_file()]
    for spec in specs:
        seg = segmenter(spec)
        found = [[i.mask for i in seg(c["rgb"], c["depth"], c["K"]).instances] for _, c, _ in caps]
        got = [tabletop_scores(masks, m) for masks, (_, _, m) in zip(found, caps)]
        ious = np.array([g[0] for g in got])
        print(f"{spec or '(defaults)'}: real captures {len(caps)}: mean IoU {ious.mean():.3f}, min {ious.min():.3f}, "
              f"spurious {sum(g[1] for g in got)}")
        if listing:
            for (name, _, m), masks, (iou, spurious) in zip(caps, found, got):
                sizes = ", ".join(str(int(k.sum())) for k in masks)
                print(f"  {name}: {len(masks)} found ({sizes} px; labelled {int(m.sum())} px), IoU {iou:.3f}, spurious {spurious}")


if __name__ == "__main__":
    run_cli(main)
