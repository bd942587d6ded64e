"""The console report every task prints after a run: ours beside the paper's, then the outputs."""

from __future__ import annotations

from dataclasses import dataclass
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


@dataclass(frozen=True)
class Column:
    """A README table column: the metric (without `_mean`), its header in words with the
    unit, and how it is shown (scale 100 for a rate in %)."""

    metric: str
    header: str
    scale: float = 1.0
    digits: int = 3


def _value(m: dict, key: str, col: Column, std: bool = True) -> str:
    if key + "_mean" not in m:
        return ""
    mean = m[key + "_mean"] * col.scale
    sd = m.get(key + "_std")
    text = f"{mean:.{col.digits}f}"
    return text + (f" ± {sd * col.scale:.{col.digits}f}" if std and isinstance(sd, float) else "")


def readme_table(jobs: list[dict], columns: list[Column], variant: str | None = None,
                 variant_label: str = "{}") -> str:
    """The README's table of a sweep: one row per model (and per value of each override that
    differs between rows), the columns' metrics with the paper's figure right after ours, one
    column per value of `variant` (an override key, e.g. the capture sweep), time in minutes.
    The full table of every job stays in the sweep's summary.md."""
    def overrides(j):
        return dict(o.split("=", 1) for o in j.get("overrides", []) if "=" in o)

    skip = {"model", "experiment", "resume", variant}
    varying = sorted({k for j in jobs for k in overrides(j)
                      if k not in skip and len({overrides(x).get(k) for x in jobs}) > 1})
    show_data = len({j.get("data") for j in jobs}) > 1 and "data" not in varying
    values = list(dict.fromkeys(overrides(j).get(variant) for j in jobs)) if variant else [None]
    rows: dict[tuple, dict] = {}
    for j in jobs:
        key = (j["model"], j.get("data") if show_data else None, *(overrides(j).get(k, "") for k in varying))
        rows.setdefault(key, {})[overrides(j).get(variant) if variant else None] = j

    def label(v):
        return f" ({variant_label.format(v)})" if variant else ""

    def paper(j, col):
        return None if j is None else (j.get("paper") or {}).get(col.metric + "_mean")

    # the paper's figure: none, one column (the same for every variant) or one per variant
    modes = {}
    for col in columns:
        figures = {(r, v): paper(by.get(v), col) for r, by in rows.items() for v in values}
        if all(f is None for f in figures.values()):
            modes[col.metric] = None
        else:
            same = all(len({figures[r, v] for v in values if figures[r, v] is not None}) <= 1 for r in rows)
            modes[col.metric] = "one" if same else "each"

    header = ["model"] + (["data"] if show_data else []) + [k.split(".")[-1] for k in varying]
    for col in columns:
        header += [f"{col.header}{label(v)}" for v in values]
        header += {None: [], "one": ["paper"], "each": [f"paper{label(v)}" for v in values]}[modes[col.metric]]
    header.append("time (min)")
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for key, by in rows.items():
        cells = [key[0]] + ([key[1] or ""] if show_data else []) + list(key[2:])
        for col in columns:
            cells += [_value(by[v]["metrics"], col.metric, col) if v in by else "" for v in values]
            figures = [paper(by.get(v), col) for v in values]
            if modes[col.metric] == "one":
                figures = [next((f for f in figures if f is not None), None)]
            if modes[col.metric] is not None:
                cells += ["—" if f is None else f"{f * col.scale:.{col.digits}f}" for f in figures]
        minutes = sum(j["metrics"].get("time/cv_seconds", 0.0) for j in by.values()) / 60
        cells.append(f"{minutes:.1f}" if minutes >= 0.05 else "< 0.1")
        lines.append("| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines) + "\n"
