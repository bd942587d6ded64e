"""Shared helpers for the benchmark scripts (timings are printed, never asserted)."""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from graspkit.environment import matmul_gflops, reference_line  # noqa: E402,F401  (the machine's reference figure)


def per_call_ms(fn, n: int = 20, warmup: int = 2) -> float:
    """Median wall time of fn() in milliseconds."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return 1000 * statistics.median(times)


def onnx_session_for(module, example, names_in, names_out, folder):
    from graspkit.export import onnx_session, save_onnx

    axes = {n: {0: "batch"} for n in [names_in, *([names_out] if isinstance(names_out, str) else names_out)]}
    return onnx_session(folder, save_onnx(module, example, folder, names_in, names_out, axes))


def report(title: str, rows: list[tuple[str, str]]) -> None:
    print(f"\n{title}  ({reference_line()})")
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"  {k:<{width}}  {v}")
