"""Inference latency per task, for a robot that asks many times: a cold CLI call (a new
`predict.py` process), a warm API call (`graspkit.load_export` once, then `predict_input`), a
warm server request (`graspkit serve`, HTTP on 127.0.0.1), p50 and p95; then 8 clients at once
against one server (requests/s and p95) and the server's peak memory (the sum of its processes'
peak RSS, VmHWM). For the nets, the same figures of the export with `export.quantize=int8`, and
the ONNX model alone: inputs/s at batch 1 and 8, fp32 and int8 (what batching could gain).

    python benchmarks/serving_benchmark.py [--requests 30] [--cold 5] [--clients 8] [--tasks scene ...]
                                           [--readme | --overrides KEY=VALUE ...]

Each task's default deep model (text: its default, tf-idf SVM) is exported from a tiny run
into logs/benchmarks/exports/<task> (and <task>_int8; kept for the next run): latency depends
on the network and the input size, not on how long it trained. Threads: OMP_NUM_THREADS (2 in
the README). --readme writes the table into docs/results.md between <!-- results:serving:start/end -->.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from common import ROOT, reference_line

EXPORTS = ROOT / "logs" / "benchmarks" / "exports"
DOC = ROOT / "docs" / "experiments" / "serving.md"
CAPTURE = ROOT / "data" / "rgbd_tabletop" / "red_mug.npz"
TOOL = ROOT / "data" / "caltech101_subset" / "wrench"
# task -> (model, train overrides beyond the task's smoke ones, input kind, input, goal ms for a warm request)
TASKS = {
    "text": ("text_svm", [], "text", "a small hand tool with a blade", 20),
    "scene": ("crop_cnn", ["trainer.max_epochs=1"], "image", str(CAPTURE), 100),
    "purpose": ("heatmap_cnn", ["trainer.max_epochs=1"], "image", None, 50),
    "shape3d": ("pointnet", ["trainer.max_epochs=1"], "rgbd", str(CAPTURE), 300),
}


def export_for(task: str, int8: bool = False, overrides: tuple[str, ...] = ()) -> Path:
    import hashlib

    from graspkit import registry

    tag = "_" + hashlib.sha1(" ".join(overrides).encode()).hexdigest()[:8] if overrides else ""
    folder = EXPORTS / (f"{task}_int8{tag}" if int8 else f"{task}{tag}")
    if (folder / "export" / "model.json").is_file():
        return folder / "export"
    model, extra, *_ = TASKS[task]
    smoke = [o for o in registry.get(task).smoke if not o.startswith("data.n_points")]  # PointNet at its own size
    cmd = [sys.executable, "train.py", f"task={task}", f"model={model}", *smoke, *extra, *overrides, "logger=none",
           f"hydra.run.dir={folder}", f"export.quantize={'int8' if int8 else 'fp32'}"]
    print("exporting:", " ".join(cmd[1:]), flush=True)
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"error: the {task} export failed: {proc.stderr.strip().splitlines()[-1:]}")
    return folder / "export"


def default_precision(model: str) -> str:
    """What `train.py model=MODEL` exports: its config's `quantize` (int8) or fp32."""
    import yaml

    return (yaml.safe_load((ROOT / "conf" / "model" / f"{model}.yaml").read_text()) or {}).get("quantize") or "fp32"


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


def _send(s, kind: str, value: str):
    if kind in ("text", "object"):
        return s.post_json({kind: value})
    return s.post_file(kind, Path(value).name, Path(value).read_bytes())


def peak_rss_mb(pid: int) -> float:
    """The sum of the peak resident sets (VmHWM) of process `pid` and its descendants."""
    import psutil

    total = 0
    root = psutil.Process(pid)
    for proc in [root, *root.children(recursive=True)]:
        try:
            status = Path(f"/proc/{proc.pid}/status").read_text()
        except OSError:
            continue
        total += next((int(line.split()[1]) for line in status.splitlines() if line.startswith("VmHWM:")), 0)
    return total / 1024


def warm_server(export: Path, kind: str, value: str, n: int, clients: int) -> dict:
    """Sequential warm requests (p50/p95 ms), then `clients` clients at once, n requests each
    (requests/s, p95 ms), then the server tree's peak RSS (MB)."""
    from graspkit.serve_client import Client, LocalServer

    out = {"sequential": []}
    with LocalServer(export) as s:
        status, body = _send(s, kind, value)
        if status != 200:
            sys.exit(f"error: the server answered {status}: {body}")
        for _ in range(n):
            t = time.perf_counter()
            _send(s, kind, value)
            out["sequential"].append(1000 * (time.perf_counter() - t))

        def client(_):
            c, ms = Client(s.url), []
            for _ in range(n):
                t = time.perf_counter()
                status, body = _send(c, kind, value)
                if status != 200:
                    raise RuntimeError(f"the server answered {status}: {body}")
                ms.append(1000 * (time.perf_counter() - t))
            return ms

        t = time.perf_counter()
        with ThreadPoolExecutor(clients) as pool:
            parallel = [m for ms in pool.map(client, range(clients)) for m in ms]
        out["throughput"] = len(parallel) / (time.perf_counter() - t)
        out["parallel_p95"] = percentiles(parallel)[1]
        out["rss_mb"] = peak_rss_mb(s.proc.pid)
    return out


def onnx_rates(export: Path, seconds: float = 3.0) -> dict:
    """Inputs/s of an export's ONNX model alone at batch 1 and 8 (random inputs of its shape)."""
    import numpy as np
    import onnxruntime as ort

    from graspkit.onnx_io import session_options

    meta = json.loads((export / "model.json").read_text())
    if meta.get("format") != "onnx":
        return {}
    session = ort.InferenceSession(str(export / meta["artifact"]), session_options(), providers=["CPUExecutionProvider"])
    spec = session.get_inputs()[0]
    if "float" not in spec.type:
        return {}
    rates = {}
    for batch in (1, 8):
        x = np.random.default_rng(0).random([batch, *spec.shape[1:]]).astype(np.float32)
        session.run(None, {spec.name: x})
        t, n = time.perf_counter(), 0
        while time.perf_counter() - t < seconds:
            session.run(None, {spec.name: x})
            n += batch
        rates[batch] = n / (time.perf_counter() - t)
    return rates


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--requests", type=int, default=30, help="warm calls per measure (and per client)")
    ap.add_argument("--cold", type=int, default=5, help="cold CLI calls per task")
    ap.add_argument("--clients", type=int, default=8, help="concurrent clients of one server")
    ap.add_argument("--tasks", nargs="+", default=list(TASKS))
    ap.add_argument("--readme", action="store_true")
    ap.add_argument("--overrides", nargs="+", default=[], metavar="KEY=VALUE",
                    help="train.py overrides for every export (e.g. model.module.tta_flip=false): what a setting costs")
    args = ap.parse_args()
    if args.readme and args.overrides:
        ap.error("--readme writes the default exports' table: give --overrides without it")
    unknown = sorted(set(args.tasks) - set(TASKS))
    if unknown:
        ap.error(f"unknown task(s) {', '.join(unknown)} (one of {', '.join(TASKS)})")
    rows, rates = [], []
    for task in args.tasks:
        model, _, kind, value, goal = TASKS[task]
        value = value or str(sorted(TOOL.glob("*.jpg"))[0])
        fp32 = export_for(task, overrides=tuple(args.overrides))
        variants = [("fp32", fp32)]
        if json.loads((fp32 / "model.json").read_text()).get("format") == "onnx":
            variants.append(("int8", export_for(task, int8=True, overrides=tuple(args.overrides))))
        for precision, export in variants:
            cold = percentiles(cold_cli(export, kind, value, args.cold))
            api = percentiles(warm_api(export, kind, value, args.requests))
            served = warm_server(export, kind, value, args.requests, args.clients)
            seq = percentiles(served["sequential"])
            what = f"--{kind}" + (f" {Path(value).name}" if kind != "text" else "")
            rows.append((task, model, precision, what, cold, api, seq, served, goal))
            print(f"{task} ({precision}): cold CLI {cold[0]:.0f}/{cold[1]:.0f} ms, warm API {api[0]:.1f}/{api[1]:.1f} ms, "
                  f"warm server {seq[0]:.1f}/{seq[1]:.1f} ms (p50/p95; goal {goal} ms); {args.clients} clients "
                  f"{served['throughput']:.1f} req/s, p95 {served['parallel_p95']:.0f} ms; peak RSS {served['rss_mb']:.0f} MB",
                  flush=True)
            r = onnx_rates(export)
            if r:
                rates.append((task, model, precision, r))
                print(f"  ONNX model alone: {r[1]:.1f} inputs/s at batch 1, {r[8]:.1f} at batch 8", flush=True)
    threads = os.environ.get("OMP_NUM_THREADS", "all")
    flags = "--overrides " + " ".join(args.overrides) if args.overrides else "--readme"
    head = [f"Latency, p50 / p95 ms (`OMP_NUM_THREADS={threads} python benchmarks/serving_benchmark.py {flags}`; "
            f"{args.cold} cold, {args.requests} warm calls; {args.clients} clients × {args.requests} requests at once; "
            f"the server's peak RSS, all its processes; {reference_line()}):", "",
            f"| task | model | weights | input | cold CLI | warm API | warm server | {args.clients} clients: req/s, p95 | "
            "server RSS MB | goal (warm p50) |", "|---|---|---|---|---|---|---|---|---|---|"]

    def row(task, model, precision, what, cold, api, seq, served, goal):
        return (f"| {task} | {model} | {precision} | {what} | {cold[0]:.0f} / {cold[1]:.0f} | {api[0]:.1f} / {api[1]:.1f} | "
                f"{seq[0]:.1f} / {seq[1]:.1f} | {served['throughput']:.1f}, {served['parallel_p95']:.0f} | "
                f"{served['rss_mb']:.0f} | ≤ {goal} |")

    full = head + [row(*r) for r in rows]
    if rates:
        full += ["", "The ONNX model alone (random inputs of its shape), inputs/s at batch 1 / batch 8:", "",
                 "| task | model | weights | batch 1 | batch 8 | batch 8 / batch 1 |", "|---|---|---|---|---|---|"]
        full += [f"| {task} | {model} | {precision} | {r[1]:.1f} | {r[8]:.1f} | {r[8] / r[1]:.2f} |"
                 for task, model, precision, r in rates]
    text = "\n".join(full) + "\n"
    print("\n" + text)
    if args.readme:  # README: each model's default export (fp32 or int8); docs/experiments/serving.md: every figure
        sys.path.insert(0, str(ROOT))
        from scripts.readme_results import replace_block

        short = "\n".join([f"Latency, p50 / p95 ms (`OMP_NUM_THREADS={threads} python benchmarks/serving_benchmark.py --readme`; "
                           f"{reference_line()}; every figure: [serving.md](docs/experiments/serving.md)):", "",
                           f"| task | model | weights | cold CLI | warm server | {args.clients} clients: req/s, p95 | server RSS MB |",
                           "|---|---|---|---|---|---|---|"]
                          + [f"| {t} | {m} | {p} | {c[0]:.0f} / {c[1]:.0f} | {q[0]:.1f} / {q[1]:.1f} | "
                             f"{v['throughput']:.1f}, {v['parallel_p95']:.0f} | {v['rss_mb']:.0f} |"
                             for t, m, p, _, c, _, q, v, _ in rows if p == default_precision(m)]) + "\n"
        replace_block("serving", f"<!-- results:serving:start -->\n{short}<!-- results:serving:end -->")
        replace_block("serving", f"<!-- results:serving:start -->\n{text}<!-- results:serving:end -->", DOC)
        print(f"docs/results.md and {DOC.relative_to(ROOT)}: serving latency")


if __name__ == "__main__":
    main()
