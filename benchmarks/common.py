"""Shared helpers for the benchmark scripts (timings are printed, never asserted)."""

from __future__ import annotations

import functools
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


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


@functools.lru_cache(maxsize=None)
def matmul_gflops(n: int = 2048, threads: int = 2, repeats: int = 5) -> float:
    """The machine's reference figure: a 2048² fp32 matmul on 2 threads, GFLOP/s (best of 5).
    Machines of one kind differ 2-3x in speed; a timing is comparable only beside this."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(threads)
    try:
        a, b = torch.randn(n, n), torch.randn(n, n)
        a @ b
        best = min(_seconds(lambda: a @ b) for _ in range(repeats))
    finally:
        torch.set_num_threads(before)
    return 2 * n**3 / best / 1e9


def _seconds(fn) -> float:
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def reference_line() -> str:
    return f"reference: 2048² fp32 matmul on 2 threads, {matmul_gflops():.0f} GFLOP/s"


def report(title: str, rows: list[tuple[str, str]]) -> None:
    print(f"\n{title}  ({reference_line()})")
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"  {k:<{width}}  {v}")
