"""The console report every task prints after a run: ours beside the paper's, then the outputs."""

from __future__ import annotations

from pathlib import Path

from rich.console import Console
from rich.table import Table


def results_table(title: str, metric_header: str = "metric") -> Table:
    table = Table(title=title)
    for col in (metric_header, "ours (mean ± std)", "paper"):
        table.add_column(col)
    return table


def show(table: Table, out: Path, where: str = "") -> None:
    console = Console()
    console.print(table)
    console.print(f"outputs: {out}{f' ({where})' if where else ''}")


def job_metric(jobs: list[dict], model: str, key: str, data: str | None = None):
    """A multirun job's metric (summary.json entries), by model (and data) name; None if absent."""
    for j in jobs:
        if j["model"] == model and (data is None or j.get("data") == data) and key in j["metrics"]:
            return j["metrics"][key]
    return None
