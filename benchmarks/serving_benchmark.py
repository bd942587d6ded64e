"""Inference latency per task, for a robot that asks many times: a cold CLI call (a new
`predict.py` process), a warm API call (`graspkit.load_export` once, then `predict_input`) and
a warm server request (`graspkit serve`, HTTP on 127.0.0.1), p50 and p95.

    python benchmarks/serving_benchmark.py [--requests 30] [--cold 5] [--readme]

Each task's default deep model (text: its default, tf-idf SVM) is exported from a tiny run
into logs/benchmarks/exports/<task> (kept for the next run): latency depends on the network
and the input size, not on how long it trained. Threads: OMP_NUM_THREADS (2 in the README).
--readme writes the table into README.md between <!-- results:serving:start/end -->.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from common import ROOT, reference_line

EXPORTS = ROOT / "logs" / "benchmarks" / "exports"
CAPTURE = ROOT / "data" / "rgbd_tabletop" / "red_mug.npz"
TOOL = ROOT / "data" / "caltech101_subset" / "wrench"
# task -> (model, train overrides beyond the task's smoke ones, input kind, input, goal ms for a warm request)
TASKS = {
    "text": ("text_svm", [], "text", "a small hand tool with a blade", 20),
    "scene": ("crop_cnn", ["trainer.max_epochs=1"], "image", str(CAPTURE), 150),
    "purpose": ("heatmap_cnn", ["trainer.max_epochs=1"], "image", None, 50),
    "shape3d": ("pointnet", ["trainer.max_epochs=1"], "rgbd", str(CAPTURE), 300),
}


def export_for(task: str) -> Path:
    from graspkit import registry

    folder = EXPORTS / task
    if (folder / "export" / "model.json").is_file():
        return folder / "export"
    model, extra, *_ = TASKS[task]
    smoke = [o for o in registry.get(task).smoke if not o.startswith("data.n_points")]  # PointNet at its own size
    cmd = [sys.executable, "train.py", f"task={task}", f"model={model}", *smoke, *extra, "logger=none",
           f"hydra.run.dir={folder}"]
    print("exporting:", " ".join(cmd[1:]), flush=True)
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"error: the {task} export failed: {proc.stderr.strip().splitlines()[-1:]}")
    return folder / "export"


def percentiles(ms: list[float]) -> tuple[float, float]:
    ms = sorted(ms)
    return statistics.median(ms), ms[min(len(ms) - 1, round(0.95 * (len(ms) - 1)))]


def cold_cli(export: Path, kind: str, value: str, n: int) -> list[float]:
    out = []
    for _ in range(n):
        t = time.perf_counter()
        proc = subprocess.run([sys.executable, "predict.py", str(export), f"--{kind}", value, "--json"], cwd=ROOT,
                              capture_output=True, text=True)
        out.append(1000 * (time.perf_counter() - t))
        if proc.returncode != 0:
            sys.exit(f"error: predict.py failed: {proc.stderr.strip()}")
    return out


def warm_api(export: Path, kind: str, value: str, n: int) -> list[float]:
    import graspkit

    predictor = graspkit.load_export(export)
    predictor.predict_input(kind, value)  # warm-up
    out = []
    for _ in range(n):
        t = time.perf_counter()
        predictor.predict_input(kind, value)
        out.append(1000 * (time.perf_counter() - t))
    return out


def warm_server(export: Path, kind: str, value: str, n: int) -> list[float]:
    from graspkit.serve_client import LocalServer

    def send(s):
        if kind in ("text", "object"):
            return s.post_json({kind: value})
        return s.post_file(kind, Path(value).name, Path(value).read_bytes())

    out = []
    with LocalServer(export) as s:
        status, body = send(s)
        if status != 200:
            sys.exit(f"error: the server answered {status}: {body}")
        for _ in range(n):
            t = time.perf_counter()
            send(s)
            out.append(1000 * (time.perf_counter() - t))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--requests", type=int, default=30, help="warm calls per measure")
    ap.add_argument("--cold", type=int, default=5, help="cold CLI calls per task")
    ap.add_argument("--tasks", nargs="+", default=list(TASKS))
    ap.add_argument("--readme", action="store_true")
    args = ap.parse_args()
    rows = []
    for task in args.tasks:
        model, _, kind, value, goal = TASKS[task]
        value = value or str(sorted(TOOL.glob("*.jpg"))[0])
        export = export_for(task)
        cold = percentiles(cold_cli(export, kind, value, args.cold))
        api = percentiles(warm_api(export, kind, value, args.requests))
        served = percentiles(warm_server(export, kind, value, args.requests))
        rows.append((task, model, f"--{kind}" + (f" {Path(value).name}" if kind != "text" else ""), cold, api, served, goal))
        print(f"{task}: cold CLI {cold[0]:.0f}/{cold[1]:.0f} ms, warm API {api[0]:.1f}/{api[1]:.1f} ms, "
              f"warm server {served[0]:.1f}/{served[1]:.1f} ms (p50/p95; goal {goal} ms)", flush=True)
    threads = os.environ.get("OMP_NUM_THREADS", "all")
    lines = [f"Latency, p50 / p95 ms (`OMP_NUM_THREADS={threads} python benchmarks/serving_benchmark.py --readme`; "
             f"{args.cold} cold, {args.requests} warm calls; {reference_line()}):", "",
             "| task | model | input | cold CLI | warm API | warm server | goal (warm p50) |", "|---|---|---|---|---|---|---|"]
    for task, model, what, cold, api, served, goal in rows:
        lines.append(f"| {task} | {model} | {what} | {cold[0]:.0f} / {cold[1]:.0f} | {api[0]:.1f} / {api[1]:.1f} | "
                     f"{served[0]:.1f} / {served[1]:.1f} | ≤ {goal} |")
    text = "\n".join(lines) + "\n"
    print("\n" + text)
    if args.readme:
        sys.path.insert(0, str(ROOT))
        from scripts.readme_results import replace_block

        replace_block("serving", f"<!-- results:serving:start -->\n{text}<!-- results:serving:end -->")
        print("README.md: serving latency")


if __name__ == "__main__":
    main()
