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

GOALS = {"overlap_f": 0.90, "iou75": 0.90, "spurious": 0.5}  # the clutter issue's goals (spurious: at most)


def _segmenter(segmentation: dict):
    from graspkit.tasks.scene.predictor import make_segmenter

    return make_segmenter({**segmentation, "variant": "depth"}, has_depth=True)


def heldout_config(cfg: dict):
    """The randomized renders of the evaluation set with held-out sensors and distractors
    (task.runner.clutter.heldout: perception.clutter.RandomizeConfig's fields)."""
    from perception.clutter import RandomizeConfig

    section = dict(cfg.get("heldout") or {})
    try:
        return RandomizeConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in section.items()})
    except TypeError as exc:
        raise GraspkitError(f"task.runner.clutter.heldout: {exc}") from None


def _score_scenes(meshes, segmenter, clutter_cfg, seed0: int, n: int, overlays: int, desc: str):
    from perception.clutter import render_clutter

    rows, scores, shown = [], [], []
    for k in tqdm(range(n), desc=desc, unit="scene", leave=False, disable=None):
        scene = render_clutter(meshes, clutter_cfg, seed=seed0 + k)
        started = time.perf_counter()
        seg = segmenter(scene.rgb, scene.depth, scene.K)
        ms = 1000 * (time.perf_counter() - started)
        s = score([i.mask for i in seg.instances], scene.labels)
        scores.append(s)
        rows.append({"scene": seed0 + k, **s.as_dict(), "ms": round(ms, 1)})
        if len(shown) < overlays:
            shown.append((scene, seg))
    return rows, scores, shown


def _write_scenes(rows: list[dict], shown: list, out: Path, stem: str) -> None:
    """<stem>_scenes.csv (one row per scene) and <stem>_overlays.png."""
    with open(out / f"{stem}_scenes.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    if shown:
        _overlays(shown, out / f"{stem}_overlays.png")


def evaluate_clutter(cfg: dict, segmentation: dict, out: Path) -> dict:
    from perception.clutter import ClutterConfig, load_meshes, mesh_split

    mesh_dir = Path(cfg["meshes_dir"])
    paths = sorted(mesh_dir.glob("*.ply"))
    if not paths:
        raise GraspkitError(f"no .ply meshes in {mesh_dir} for the clutter benchmark")
    names = mesh_split([p.stem for p in paths], int(cfg.get("test_every", 4)))[cfg.get("meshes", "test")]
    meshes = load_meshes([mesh_dir / f"{n}.ply" for n in names])
    segmenter = _segmenter(segmentation)
    seed0, n = int(cfg.get("seed", 1000)), int(cfg["scenes"])
    rows, scores, shown = _score_scenes(meshes, segmenter, ClutterConfig(), seed0, n, int(cfg.get("overlays", 4)),
                                        "clutter scenes")
    mean = average(scores)
    metrics = {f"eval/clutter_{key}": float(v) for key, v in mean.items()}
    metrics["eval/clutter_seg_ms_median"] = float(np.median([r["ms"] for r in rows]))
    metrics["eval/clutter_meshes"] = len(names)
    metrics["clutter/per_scene"] = rows
    _write_scenes(rows, shown, out, "clutter")
    n_held = int(cfg.get("heldout_scenes", 0) or 0)
    if n_held > 0:  # the same test meshes, rendered by sensors and with distractors no setting was chosen on
        held_cfg = ClutterConfig(randomize=heldout_config(cfg))
        held_rows, held_scores, held_shown = _score_scenes(meshes, segmenter, held_cfg, seed0 + 50_000, n_held,
                                                           int(cfg.get("overlays", 4)), "held-out renders")
        metrics.update({f"eval/clutter_heldout_{key}": float(v) for key, v in average(held_scores).items()})
        metrics["clutter/heldout_per_scene"] = held_rows
        _write_scenes(held_rows, held_shown, out, "clutter_heldout")
    tabletop = Path(cfg["tabletop_dir"]) if cfg.get("tabletop_dir") else None
    if tabletop is not None:
        metrics.update(_tabletop(tabletop, segmenter, out))
    return metrics


def _tabletop(folder: Path, segmenter, out: Path) -> dict:
    from perception.image_io import read_rgbd

    captures = sorted(folder.glob("*.npz"))
    if not captures:
        raise GraspkitError(f"no RGB-D captures (.npz) in {folder}")
    counts, shown = [], []
    for path in captures:
        c = read_rgbd(path)
        seg = segmenter(c["rgb"], c["depth"], c["K"])
        counts.append(len(seg.instances))
        shown.append((path.stem, c["rgb"], seg))
    with open(out / "tabletop_counts.csv", "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["capture", "objects"])
        writer.writerows((p.stem, k) for p, k in zip(captures, counts))
    _tabletop_overlays(shown, out / "tabletop_overlays.png")
    return {"eval/tabletop_captures": len(captures), "eval/tabletop_one_object": float(np.mean(np.array(counts) == 1))}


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
    """clutter.md: the benchmark's figures beside the goals; with held-out renders, a column for them."""
    held = "eval/clutter_heldout_scenes" in metrics

    def m(k, prefix="eval/clutter_"):
        return metrics.get(f"{prefix}{k}", float("nan"))

    def cell(fmt, *keys):
        ours = fmt.format(*(m(k) for k in keys))
        return ours + (" | " + fmt.format(*(m(k, "eval/clutter_heldout_") for k in keys)) if held else "")

    head = "| metric | ours | goal |" if not held else "| metric | calibrated renders | held-out sensors and distractors | goal |"
    lines = [f"Rendered cluttered tables: {int(m('scenes'))} scenes of {int(m('meshes'))} held-out YCB meshes "
             + (f"with the calibrated sensor, and {int(m('scenes', 'eval/clutter_heldout_'))} randomized renders of them "
                "(sensor models and distractor kinds no setting was chosen on) " if held else "")
             + "(UOIS metrics, averaged over scenes)", "", head, "|---|---|---|" + ("---|" if held else "")]
    lines += [f"| overlap P / R / F | {cell('{:.3f} / {:.3f} / {:.3f}', 'overlap_p', 'overlap_r', 'overlap_f')} | F ≥ {GOALS['overlap_f']} |",
              f"| boundary P / R / F | {cell('{:.3f} / {:.3f} / {:.3f}', 'boundary_p', 'boundary_r', 'boundary_f')} | |",
              f"| objects at IoU ≥ 0.75 | {cell('{:.3f}', 'iou75')} | ≥ {GOALS['iou75']} |",
              f"| spurious objects / scene | {cell('{:.2f}', 'spurious')} | ≤ {GOALS['spurious']} |"]
    pad = " | " if held else ""
    lines.append(f"| segmentation ms / capture (median) | {metrics.get('eval/clutter_seg_ms_median', float('nan')):.0f}{pad} | ≤ 300 |")
    if "eval/tabletop_one_object" in metrics:
        lines.append(f"| rgbd_tabletop captures with exactly one object | {metrics['eval/tabletop_one_object']:.2f} "
                     f"of {metrics['eval/tabletop_captures']}{pad} | 1.00 |")
    if "eval/open_set_acc" in metrics:
        lines.append(f"| open-set accuracy (balanced) | {metrics['eval/open_set_acc']:.3f} "
                     f"({metrics['eval/open_set_balanced_acc']:.3f}){pad} | |")
    path.write_text("\n".join(lines) + "\n")
