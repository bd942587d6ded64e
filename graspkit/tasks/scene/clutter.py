"""The scene task's segmentation benchmark on cluttered tables (experiment=scene_clutter):
rendered tables of held-out YCB meshes with exact instance labels (perception/clutter.py),
scored with the UOIS metrics (evaluation/instances.py), and every real table capture of
rgbd_tabletop, each of which holds exactly one object."""

from __future__ import annotations

import csv
import time
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from evaluation.instances import average, score
from graspkit.errors import GraspkitError

GOALS = {"overlap_f": 0.90, "iou75": 0.85, "spurious": 0.3, "ms": 100,  # the issues' goals (spurious, ms: at most)
         "real_mean": 0.92, "real_min": 0.80}  # the labelled real captures: mean and every capture's IoU, none spurious
NAMES = {"depth": "rules (depth)", "learned": "learned (U-Net)", "edge": "the paper's edges"}
SETS = {"calibrated": "calibrated renders", "heldout": "held-out sensors and distractors"}


def key(segmenter: str, which: str, metric: str) -> str:
    """The metrics.json key of one figure: eval/clutter/<segmenter>/<set>/<metric>."""
    return f"eval/clutter/{segmenter}/{which}/{metric}"


def segmenters(cfg: dict, segmentation: dict) -> dict:
    """The segmenters the benchmark scores (task.runner.clutter.segmenters), by variant name."""
    from graspkit.tasks.scene.predictor import make_segmenter

    names = list(cfg.get("segmenters") or ["depth"])
    unknown = [n for n in names if n not in ("depth", "learned")]
    if unknown:
        raise GraspkitError(f"task.runner.clutter.segmenters: unknown {unknown} (depth, learned)")
    return {n: make_segmenter({**segmentation, "variant": n}, has_depth=True) for n in names}


def heldout_config(cfg: dict):
    """The renders of the evaluation set with held-out sensors and distractors
    (task.runner.clutter.heldout: perception.clutter.RandomizeConfig's fields, and `flat_long`,
    the share of flat and long objects lying against others)."""
    from perception.clutter import ClutterConfig, RandomizeConfig

    section = dict(cfg.get("heldout") or {})
    try:
        flat_long = float(section.pop("flat_long", 0.0))
    except (TypeError, ValueError):
        raise GraspkitError("task.runner.clutter.heldout.flat_long must be a share between 0 and 1") from None
    if not 0.0 <= flat_long <= 1.0:
        raise GraspkitError("task.runner.clutter.heldout.flat_long must be a share between 0 and 1")
    try:
        randomize = RandomizeConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in section.items()})
    except TypeError as exc:
        raise GraspkitError(f"task.runner.clutter.heldout: {exc}") from None
    return ClutterConfig(randomize=randomize, flat_long=flat_long)


def _score_scenes(meshes, segs: dict, clutter_cfg, seed0: int, n: int, overlays: int, desc: str):
    """Every segmenter on the same n renders: per-scene rows, scores and failure counts per
    segmenter, and the first `overlays` scenes with each segmenter's result."""
    from evaluation.instances import failures
    from perception.clutter import render_clutter

    rows, scores, fails, shown = [], {s: [] for s in segs}, {s: [] for s in segs}, {s: [] for s in segs}
    for k in tqdm(range(n), desc=desc, unit="scene", leave=False, disable=None):
        scene = render_clutter(meshes, clutter_cfg, seed=seed0 + k)
        for name, segmenter in segs.items():
            started = time.perf_counter()
            seg = segmenter(scene.rgb, scene.depth, scene.K)
            ms = 1000 * (time.perf_counter() - started)
            masks = [i.mask for i in seg.instances]
            sc, fc = score(masks, scene.labels), failures(masks, scene.labels, scene.surface, scene.heights)
            scores[name].append(sc)
            fails[name].append(fc)
            rows.append({"segmenter": name, "scene": seed0 + k, **sc.as_dict(), **fc, "ms": round(ms, 1)})
            if len(shown[name]) < overlays:
                shown[name].append((scene, seg))
    return rows, scores, fails, shown


def _summarize(segs, which: str, rows, scores, fails) -> dict:
    from evaluation.instances import FAILURES

    metrics = {}
    for name in segs:
        metrics.update({key(name, which, m): float(v) for m, v in average(scores[name]).items()})
        metrics.update({key(name, which, f): int(sum(fc[f] for fc in fails[name])) for f in FAILURES})
        metrics[key(name, which, "ms_median")] = float(np.median([r["ms"] for r in rows if r["segmenter"] == name]))
    return metrics


def _write_scenes(rows: list[dict], shown: dict, out: Path, stem: str) -> None:
    """<stem>_scenes.csv (one row per scene and segmenter) and <stem>_overlays.png per segmenter
    (the first segmenter's without a suffix)."""
    with open(out / f"{stem}_scenes.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    for i, (name, scenes) in enumerate(shown.items()):
        if scenes:
            _overlays(scenes, out / (f"{stem}_overlays.png" if i == 0 else f"{stem}_{name}_overlays.png"))


def evaluate_clutter(cfg: dict, segmentation: dict, out: Path) -> dict:
    from perception.clutter import ClutterConfig, load_meshes, mesh_split

    mesh_dir = Path(cfg["meshes_dir"])
    paths = sorted(mesh_dir.glob("*.ply"))
    if not paths:
        raise GraspkitError(f"no .ply meshes in {mesh_dir} for the clutter benchmark")
    names = mesh_split([p.stem for p in paths], int(cfg.get("test_every", 4)))[cfg.get("meshes", "test")]
    meshes = load_meshes([mesh_dir / f"{n}.ply" for n in names])
    segs = segmenters(cfg, segmentation)
    seed0, n, shown_n = int(cfg.get("seed", 1000)), int(cfg["scenes"]), int(cfg.get("overlays", 4))
    metrics = {"eval/clutter_segmenters": list(segs), "eval/clutter_meshes": len(names)}
    rows, scores, fails, shown = _score_scenes(meshes, segs, ClutterConfig(), seed0, n, shown_n, "clutter scenes")
    metrics.update(_summarize(segs, "calibrated", rows, scores, fails))
    metrics["clutter/per_scene"] = rows
    _write_scenes(rows, shown, out, "clutter")
    n_held = int(cfg.get("heldout_scenes", 0) or 0)
    if n_held > 0:  # the same test meshes, rendered by sensors and with distractors no setting was chosen on
        held_cfg = heldout_config(cfg)
        rows, scores, fails, shown = _score_scenes(meshes, segs, held_cfg, seed0 + 50_000, n_held, shown_n,
                                                   "held-out renders")
        metrics.update(_summarize(segs, "heldout", rows, scores, fails))
        metrics["clutter/heldout_per_scene"] = rows
        _write_scenes(rows, shown, out, "clutter_heldout")
    tabletop = Path(cfg["tabletop_dir"]) if cfg.get("tabletop_dir") else None
    if tabletop is not None:
        for i, (name, segmenter) in enumerate(segs.items()):
            metrics.update(_tabletop(tabletop, segmenter, out, name, "" if i == 0 else f"_{name}"))
    return metrics


def tabletop_scores(masks: list[np.ndarray], truth: np.ndarray) -> tuple[float, int]:
    """(IoU of the found object that best matches the labelled one, spurious objects): every other
    object found counts as spurious, and so does the best match below IoU 0.5 (then nothing was found)."""
    truth = truth.astype(bool)
    ious = [float((m & truth).sum() / max((m | truth).sum(), 1)) for m in masks]
    best = max(ious, default=0.0)
    return best, len(masks) - (1 if best >= 0.5 else 0)


def _tabletop(folder: Path, segmenter, out: Path, name: str, suffix: str) -> dict:
    """Every real capture of `folder`: objects found and, where `masks/<capture>_mask.png` labels
    its object, the IoU of the best match and the spurious objects."""
    from perception.image_io import read_mask, read_rgbd

    captures = sorted(folder.glob("*.npz"))
    if not captures:
        raise GraspkitError(f"no RGB-D captures (.npz) in {folder}")
    rows, shown = [], []
    for path in captures:
        c = read_rgbd(path)
        seg = segmenter(c["rgb"], c["depth"], c["K"])
        row = {"capture": path.stem, "objects": len(seg.instances), "iou": "", "spurious": ""}
        labelled = folder / "masks" / f"{path.stem}_mask.png"
        if labelled.is_file():
            truth = read_mask(labelled, c["rgb"].shape[:2])
            row["iou"], row["spurious"] = tabletop_scores([i.mask for i in seg.instances], truth)
        rows.append(row)
        shown.append((path.stem, c["rgb"], seg))
    with open(out / f"tabletop{suffix}.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows([{**r, "iou": f"{r['iou']:.3f}" if r["iou"] != "" else ""} for r in rows])
    _tabletop_overlays(shown, out / f"tabletop_overlays{suffix}.png")
    metrics = {key(name, "tabletop", "captures"): len(captures),
               key(name, "tabletop", "one_object"): float(np.mean([r["objects"] == 1 for r in rows]))}
    scored = [r for r in rows if r["iou"] != ""]
    if scored:
        ious = np.array([r["iou"] for r in scored])
        metrics.update({key(name, "tabletop", "labelled"): len(scored), key(name, "tabletop", "mean_iou"): float(ious.mean()),
                        key(name, "tabletop", "min_iou"): float(ious.min()),
                        key(name, "tabletop", "iou80"): float(np.mean(ious >= 0.80)),
                        key(name, "tabletop", "spurious"): int(sum(r["spurious"] for r in scored))})
    return metrics


def _colour(labels: np.ndarray) -> np.ndarray:
    palette = np.random.default_rng(3).integers(60, 255, (max(int(labels.max()), 1) + 1, 3))
    palette[0] = 0
    return palette[labels].astype(np.uint8)


def _label_image(seg, shape) -> np.ndarray:
    labels = np.zeros(shape, np.int32)
    for k, inst in enumerate(seg.instances, start=1):
        labels[inst.mask] = k
    return labels


def _overlays(shown, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(shown), 3, figsize=(10, 2.6 * len(shown)), squeeze=False)
    for row, (scene, seg) in zip(axes, shown):
        for ax, img, title in zip(row, (scene.rgb, _colour(scene.labels), _colour(_label_image(seg, scene.labels.shape))),
                                  ("rendered RGB", f"truth: {len(scene.objects)} objects", f"found: {len(seg.instances)}")):
            ax.imshow(img)
            ax.set_title(title, fontsize=9)
            ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def _tabletop_overlays(shown, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = 5
    rows = (len(shown) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3 * cols, 2.4 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, (name, rgb, seg) in zip(axes.ravel(), shown):
        over = rgb.copy()
        labels = _label_image(seg, rgb.shape[:2])
        over[labels > 0] = (0.5 * over[labels > 0] + 0.5 * _colour(labels)[labels > 0]).astype(np.uint8)
        ax.imshow(over)
        ax.set_title(f"{name}: {len(seg.instances)} object(s)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)


def write_table(metrics: dict, path: Path) -> None:
    """clutter.md: every segmenter on every evaluation set, beside the goals."""
    segs = list(metrics.get("eval/clutter_segmenters") or [])
    sets = [w for w in SETS if segs and key(segs[0], w, "scenes") in metrics]

    def m(seg, which, metric):
        return metrics.get(key(seg, which, metric), float("nan"))

    counts = ", ".join(f"{int(m(segs[0], w, 'scenes'))} {SETS[w]}" for w in sets)
    lines = [f"Cluttered tables: {counts} of {metrics.get('eval/clutter_meshes', '?')} held-out YCB meshes (UOIS metrics "
             "averaged over scenes; failures summed over them); every real rgbd_tabletop capture shows one object, "
             "labelled by the source's own segmentation (data/rgbd_tabletop/masks).", "",
             "| segmenter | evaluation set | overlap F | objects at IoU ≥ 0.75 | spurious / scene | robot parts / off-table kept "
             "| splits / merges / flat missed | ms / capture |", "|---|---|---|---|---|---|---|---|"]
    for seg in segs:
        for w in sets:
            lines.append(f"| {NAMES.get(seg, seg)} | {SETS[w]} | {m(seg, w, 'overlap_f'):.3f} | {m(seg, w, 'iou75'):.3f} "
                         f"| {m(seg, w, 'spurious'):.2f} | {m(seg, w, 'robot_kept'):.0f} / {m(seg, w, 'off_table_kept'):.0f} "
                         f"| {m(seg, w, 'splits'):.0f} / {m(seg, w, 'merges'):.0f} / {m(seg, w, 'missed_flat'):.0f} "
                         f"| {m(seg, w, 'ms_median'):.0f} |")
        if key(seg, "tabletop", "one_object") in metrics:
            lines.append(f"| {NAMES.get(seg, seg)} | rgbd_tabletop: one object found | "
                         f"{m(seg, 'tabletop', 'one_object') * m(seg, 'tabletop', 'captures'):.0f} of "
                         f"{m(seg, 'tabletop', 'captures'):.0f} | | | | | |")
        if key(seg, "tabletop", "mean_iou") in metrics:
            lines.append(f"| {NAMES.get(seg, seg)} | rgbd_tabletop: the {m(seg, 'tabletop', 'labelled'):.0f} labelled real "
                         f"captures, IoU mean (min) | {m(seg, 'tabletop', 'mean_iou'):.3f} ({m(seg, 'tabletop', 'min_iou'):.3f}) "
                         f"| {m(seg, 'tabletop', 'iou80') * m(seg, 'tabletop', 'labelled'):.0f} at IoU ≥ 0.80 "
                         f"| {m(seg, 'tabletop', 'spurious'):.0f} in all | | | |")
    lines.append(f"| goal | held-out renders | ≥ {GOALS['overlap_f']} | ≥ {GOALS['iou75']} | ≤ {GOALS['spurious']} | 0 / 0 "
                 f"| | learned ≤ {GOALS['ms']} |")
    lines.append(f"| goal | the labelled real captures, IoU mean (min) | ≥ {GOALS['real_mean']} (≥ {GOALS['real_min']}) | | "
                 f"0 in all | | | |")
    if "eval/open_set_acc" in metrics:
        lines += ["", f"Open set: accuracy {metrics['eval/open_set_acc']:.3f} (balanced {metrics['eval/open_set_balanced_acc']:.3f})."]
    path.write_text("\n".join(lines) + "\n")


def headline(metrics: dict) -> tuple[str, float, float] | None:
    """(segmenter, overlap F, IoU >= 0.75) of the first segmenter on the calibrated renders."""
    segs = metrics.get("eval/clutter_segmenters") or []
    if not segs or key(segs[0], "calibrated", "overlap_f") not in metrics:
        return None
    return segs[0], metrics[key(segs[0], "calibrated", "overlap_f")], metrics[key(segs[0], "calibrated", "iou75")]
