"""Copy a paper experiment's summary.md into the README (never typed by hand).

    python scripts/readme_results.py text logs/paper_text
replaces the block between <!-- results:text:start --> and <!-- results:text:end --> with the
sweep's summary.md, a line naming the command, and (where the task has one) a comparison
computed from its summary.json.
"""

import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent

PROTOCOL = {
    "text": "lenient accuracy, mean ± std over 10 repeats of stratified 10-fold CV",
    "purpose": "UMD-i, 4 rounds of random category halves; rates in %, mean ± std over rounds",
    "scene": "accuracy on the held-out 30% of class-balanced random splits, mean ± std over repeats",
    "shape3d": "rendered captures of real YCB meshes; accuracy, mean ± std over folds",
}


def comparisons(task: str, jobs: list[dict]) -> list[str]:
    def metric(model, key, data=None):
        for j in jobs:
            if j["model"] == model and (data is None or j.get("data") == data) and key in j["metrics"]:
                return j["metrics"][key]
        return None

    lines = []
    if task == "purpose":
        glm, cnn = metric("grasp_glm", "eval/grasp_fpfn_mean"), metric("heatmap_cnn", "eval/grasp_fpfn_mean")
        if glm is not None and cnn is not None:
            verdict = "lower" if cnn < glm else "higher"
            lines.append(f"- Grasp maps, mean of FP and FN rates: heatmap_cnn {cnn:.2f}% vs grasp_glm {glm:.2f}% "
                         f"on the same splits: the CNN is {abs(glm - cnn):.2f} points {verdict}.")
    if task == "scene":
        for data in sorted({j.get("data") for j in jobs if j.get("data")}):
            b, c = metric("bovw_svm", "eval/acc_mean", data), metric("crop_cnn", "eval/acc_mean", data)
            if b is not None and c is not None:
                verdict = "beats" if c > b else "does not beat"
                line = f"- {data}: crop_cnn {c:.3f} vs bovw_svm {b:.3f}: the CNN {verdict} BoVW ({c - b:+.3f})"
                lines.append(line + paired_splits(metric, data) + ".")
    if task == "shape3d":
        for j in jobs:
            m = j["metrics"]
            if "eval/acc_seen_mean" in m:
                lines.append(f"- {j['model']} ({' '.join(j['overrides'])}): seen {m['eval/acc_seen_mean']:.3f}, "
                             f"unseen {m['eval/acc_unseen_mean']:.3f}")
    return lines


def paired_splits(metric, data) -> str:
    """Both classifiers ran on the same splits: their per-split accuracies side by side and the
    standard error of the mean paired difference, which says whether the gap is larger than the
    split-to-split noise."""
    pairs = []
    while True:
        b, c = (metric(m, f"eval/acc_repeat{len(pairs)}", data) for m in ("bovw_svm", "crop_cnn"))
        if b is None or c is None:
            break
        pairs.append((c, b))
    if len(pairs) < 2:
        return ""
    diffs = np.array([c - b for c, b in pairs])
    mean, se = diffs.mean(), diffs.std(ddof=1) / np.sqrt(len(diffs))
    per_split = ", ".join(f"{c:.3f}/{b:.3f}" for c, b in pairs)
    return (f"; per split CNN/BoVW {per_split}; paired difference {mean:+.3f} ± {se:.3f} (standard error over "
            f"{len(diffs)} splits; CNN ahead on {sum(d > 0 for d in diffs)}, behind on {sum(d < 0 for d in diffs)})")


def main(task: str, sweep_dir: str) -> None:
    sweep = Path(sweep_dir)
    if not (sweep / "summary.md").is_file():
        sys.exit(f"error: {sweep}/summary.md not found (run the multirun first)")
    summary = (sweep / "summary.md").read_text()
    # the sweep plot's link is relative to the sweep folder, not to the README
    summary = "\n".join(l for l in summary.splitlines() if not l.startswith("![")).rstrip() + "\n"
    jobs = json.loads((sweep / "summary.json").read_text()) if (sweep / "summary.json").is_file() else []
    seconds = sum(j["metrics"].get("time/cv_seconds", 0) for j in jobs)
    extra = comparisons(task, jobs)
    block = (
        f"<!-- results:{task}:start -->\n"
        f"Produced by `python train.py -m experiment=paper_{task} hydra.sweep.dir=logs/{sweep.name}` "
        f"(copied from its summary.md by `python scripts/readme_results.py {task} logs/{sweep.name}`; "
        f"{PROTOCOL.get(task, '')}; protocol time {seconds / 60:.1f} min on this machine).\n\n"
        + ("\n".join(extra) + "\n\n" if extra else "")
        + f"{summary}"
        f"<!-- results:{task}:end -->"
    )
    replace_block(task, block)
    print(f"README.md: {task} results from {sweep}")


def replace_block(name: str, block: str) -> None:
    """Put `block` (which starts and ends with the markers) between README's markers for `name`."""
    readme = ROOT / "README.md"
    text = readme.read_text()
    start, end = f"<!-- results:{name}:start -->", f"<!-- results:{name}:end -->"
    if start not in text or end not in text:
        sys.exit(f"error: README.md has no {start} ... {end} block")
    head, rest = text.split(start, 1)
    _, tail = rest.split(end, 1)
    readme.write_text(head + block + tail)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: readme_results.py TASK SWEEP_DIR")
    main(*sys.argv[1:])
