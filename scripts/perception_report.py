"""Figures of the classical perception core on the vendored real data, as Markdown:
coins counted by the paper's segmentation, components per rgbd_tabletop scene (the paper's
edges vs. the depth variant), the depth noise of the real captures (what the renderer is
calibrated to) and, given a shape3d export, the grasp type predicted for every real capture.

    python scripts/perception_report.py [--shape3d-export DIR] [--readme]
--readme puts the report into docs/experiments/scene.md between <!-- results:perception:start/end -->
(the README links it).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
from hydra import compose, initialize_config_dir  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402
from skimage import data as skdata  # noqa: E402

import graspkit.config  # noqa: E402,F401  (registers the config resolvers)
from graspkit.tasks.scene.predictor import make_segmenter  # noqa: E402
from perception.render import calibrate_noise  # noqa: E402


def report(shape3d_export: str | None) -> str:
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=["task=scene"])
    seg = OmegaConf.to_container(cfg.task.runner.segmentation, resolve=True)
    coins = np.repeat(skdata.coins()[:, :, None], 3, axis=2)
    lines = [f"- `coins.png` (24 coins), the paper's edge segmentation (conf/task/scene.yaml): "
             f"**{len(make_segmenter(seg, False)(coins).instances)}** components.", ""]
    paths = sorted((ROOT / "data" / "rgbd_tabletop").glob("*.npz"))
    predictor = None
    if shape3d_export:
        from graspkit.tasks.shape3d.predictor import Shape3DPredictor

        predictor = Shape3DPredictor(shape3d_export)
    header = ["capture", "edge components (paper)", "depth components", "depth object area (px)"]
    if predictor:
        header += ["object points", "clusters above table", "grasp type (score)"]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for p in paths:
        with np.load(p, allow_pickle=False) as c:
            cap = {"rgb": c["rgb"], "depth": c["depth"].astype(np.float32), "K": c["K"]}
        edge = make_segmenter(seg, False)(cap["rgb"]).instances
        depth = make_segmenter(seg, True)(cap["rgb"], cap["depth"], cap["K"]).instances
        row = [p.stem, str(len(edge)), str(len(depth)), " ".join(str(i.area) for i in depth)]
        if predictor:
            r = predictor.predict(predictor.cloud_from_rgbd(cap))
            row += [str(r["points"]), str(r["clusters_above_table"]),
                    f"{r['grasp_type']} ({r['probabilities'][r['grasp_type']]:.2f})"]
        lines.append("| " + " | ".join(row) + " |")
    noise = calibrate_noise(paths)
    lines += ["", f"- Real depth noise (RANSAC table plane, inliers within 2 cm): residual std "
              f"{1000 * noise['table_residual_std_m']:.2f} mm at a mean table depth of {noise['table_depth_m']:.2f} m; "
              f"{100 * noise['lower_half_hole_fraction']:.1f} % of the lower half of the images has no reading."]
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--shape3d-export", help="a shape3d export folder: also classify every real capture")
    ap.add_argument("--readme", action="store_true", help="write the report into docs/experiments/scene.md")
    args = ap.parse_args()
    text = report(args.shape3d_export)
    print(text)
    if args.readme:
        from scripts.readme_results import replace_block

        cmd = "python scripts/perception_report.py" + (f" --shape3d-export {args.shape3d_export}" if args.shape3d_export else "") + " --readme"
        short = text if args.shape3d_export else compact(text)
        doc = ROOT / "docs" / "experiments" / "scene.md"
        replace_block("perception", f"<!-- results:perception:start -->\nProduced by `{cmd}`.\n\n{short}<!-- results:perception:end -->", doc)
        print(f"{doc.relative_to(ROOT)}: perception report")


def compact(text: str) -> str:
    """The report with its per-capture table folded into one line (for the README)."""
    rows = [line.split(" | ") for line in text.splitlines() if line.startswith("| ") and not line.startswith("| capture")]
    rest = [line for line in text.splitlines() if not line.startswith("|")]
    edge = ", ".join(f"{r[0][2:]} {r[1]}" for r in rows)
    depth = sorted({r[2] for r in rows})
    line = (f"- The {len(rows)} real `rgbd_tabletop` captures: edge components (the paper's pipeline) {edge}; "
            f"depth variant: {' or '.join(depth)} object(s) on each.")
    out, placed = [], False
    for item in rest:
        if item.startswith("- Real depth noise") and not placed:
            out.append(line)
            placed = True
        out.append(item)
    return "\n".join(l for l in out if l.strip() or not out) .replace("\n\n\n", "\n\n") + "\n"


if __name__ == "__main__":
    main()
