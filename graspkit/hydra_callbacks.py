"""Hydra callback: at the end of every multirun, summarise the jobs in the sweep dir.

Writes `summary.json` (a list of {overrides, model, metrics, paper}), `summary.md` (ours
beside the paper's numbers) and, when jobs wrote `per_object.csv`, `per_object.md` (one
column of ✓/○/× per model, the paper's Tables VII/VIII).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import yaml
from hydra.experimental.callback import Callback
from omegaconf import DictConfig


def collect_jobs(sweep_dir: Path) -> list[dict]:
    jobs = []
    for metrics_file in sorted(Path(sweep_dir).glob("*/metrics.json"), key=lambda p: job_number(p.parent)):
        job_dir = metrics_file.parent
        cfg_file, ovr_file = job_dir / ".hydra" / "config.yaml", job_dir / ".hydra" / "overrides.yaml"
        cfg = yaml.safe_load(cfg_file.read_text()) if cfg_file.is_file() else {}
        model = (cfg or {}).get("model", {}) or {}
        jobs.append({
            "job": job_dir.name,
            "optimized_metric": _optimized_metric(cfg_file),
            "overrides": yaml.safe_load(ovr_file.read_text()) if ovr_file.is_file() else [],
            "task": ((cfg or {}).get("task") or {}).get("name"),
            "model": model.get("name", job_dir.name),
            "data": ((cfg or {}).get("data") or {}).get("name"),
            "metrics": {**json.loads(metrics_file.read_text()), **_timing(job_dir)},
            "environment": _read_json(job_dir / "environment.json"),
            "paper": model.get("paper") or {},
        })
    return jobs


def _optimized_metric(cfg_file: Path) -> str | None:
    if not cfg_file.is_file():
        return None
    try:
        from omegaconf import OmegaConf

        return OmegaConf.select(OmegaConf.load(cfg_file), "optimized_metric")
    except Exception:  # an interpolation this process cannot resolve: no headline metric
        return None


def swept_values(jobs: list[dict]) -> dict[str, list[str]]:
    """Override keys whose value differs between jobs -> each job's value (as written)."""
    per_job = [dict(o.split("=", 1) for o in j["overrides"] if "=" in o) for j in jobs]
    keys = sorted({k for ov in per_job for k in ov})
    return {k: [ov.get(k, "(default)") for ov in per_job] for k in keys
            if len({ov.get(k, "(default)") for ov in per_job}) > 1}


def _as_number(text: str):
    try:
        return float(text)
    except ValueError:
        return None


def sweep_plot(jobs: list[dict], path: Path) -> Path | None:
    """The optimised metric against each swept value (one panel per swept key): every job a
    dot, the mean over the other keys' values a line. Returns the PNG, or None if nothing varies."""
    swept = swept_values(jobs)
    metric = next((j["optimized_metric"] for j in jobs if j.get("optimized_metric")), None)
    if not swept or metric is None or not any(metric in j["metrics"] for j in jobs):
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(swept), figsize=(4.2 * len(swept), 3.4), squeeze=False)
    y = [j["metrics"].get(metric, float("nan")) for j in jobs]
    for ax, (key, values) in zip(axes[0], swept.items()):
        numeric = all(_as_number(v) is not None for v in values)
        levels = sorted(set(values), key=_as_number) if numeric else sorted(set(values), key=values.index)
        xs = [_as_number(v) for v in values] if numeric else [levels.index(v) for v in values]
        ax.scatter(xs, y, alpha=0.6)
        centres = [_as_number(v) if numeric else i for i, v in enumerate(levels)]
        means = [float(np.nanmean([yy for yy, v in zip(y, values) if v == level])) for level in levels]
        ax.plot(centres, means, "-o", color="C1", label="mean")
        if not numeric:
            ax.set_xticks(range(len(levels)), [lv[-18:] for lv in levels], rotation=30, ha="right", fontsize=8)
        ax.set_xlabel(key, fontsize=9)
        ax.set_ylabel(metric, fontsize=9)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _timing(job_dir: Path) -> dict:
    return _read_json(job_dir / "timing.json") or {}


def _read_json(path: Path):
    return json.loads(path.read_text()) if path.is_file() else None


def job_number(path: Path) -> int:
    """A sweep job folder's number (`3_text_cnn` -> 3); other folders sort last."""
    head = path.name.split("_", 1)[0]
    return int(head) if head.isdigit() else 10**9


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|")  # a pipe would split a Markdown table cell


def _fmt(value) -> str:
    return f"{value:.3f}" if isinstance(value, float) else str(value)


def summary_markdown(jobs: list[dict]) -> str:
    """One row per job: the `_mean` metrics as mean ± std, then the paper's value for each."""
    means = sorted({k for j in jobs for k in j["metrics"] if k.endswith("_mean") and not k.startswith("time/")})
    headline = [k for k in means if any(k in j["paper"] for j in jobs)] or means
    others = [k for k in means if k not in headline]
    header = ["model", "data", "overrides"] + [f"{k} (ours)" for k in headline] + [f"{k} (paper)" for k in headline] + others + ["cv seconds"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for j in jobs:
        m = j["metrics"]

        def ours(k):
            if k not in m:
                return ""
            std = m.get(k[: -len("_mean")] + "_std")
            return f"{m[k]:.3f} ± {std:.3f}" if isinstance(std, float) else _fmt(m[k])

        row = [j["model"], j.get("data") or "", " ".join(j["overrides"]) or "(defaults)"]
        row += [ours(k) for k in headline]
        row += [_fmt(j["paper"][k]) if k in j["paper"] else "—" for k in headline]
        row += [ours(k) for k in others]
        row += [_fmt(m.get("time/cv_seconds", ""))]
        lines.append("| " + " | ".join(_cell(c) for c in row) + " |")
    return "\n".join(lines) + "\n"


def per_object_markdown(sweep_dir: Path, jobs: list[dict]) -> str | None:
    columns, rows = [], {}
    for j in jobs:
        path = Path(sweep_dir) / j["job"] / "per_object.csv"
        if not path.is_file():
            continue
        with open(path, newline="") as fh:
            reader = csv.reader(fh)
            header = next(reader)
            columns.append(j["model"])
            for r in reader:
                entry = rows.setdefault(r[0], {"label": r[1], "accepted": r[2]})
                entry[j["model"]] = r[-1]
    if not columns:
        return None
    header = ["object", "label", "accepted (lenient)"] + columns
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for obj, entry in rows.items():
        cells = [obj, entry["label"], entry["accepted"]] + [entry.get(c, "") for c in columns]
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    legend = "\n✓ right in every repeat, ○ in some, × in none (lenient rule).\n"
    return "\n".join(lines) + "\n" + legend


def write_summary(sweep_dir: Path) -> list[dict]:
    sweep_dir = Path(sweep_dir)
    jobs = collect_jobs(sweep_dir)
    (sweep_dir / "summary.json").write_text(json.dumps(jobs, indent=2, ensure_ascii=False) + "\n")
    text = summary_markdown(jobs)
    # Per-job tables (e.g. the purpose task's Table II / III analogues) follow the summary.
    for j in jobs:
        tables = sweep_dir / j["job"] / "tables.md"
        if tables.is_file():
            text += "\n" + tables.read_text()
    plot = sweep_plot(jobs, sweep_dir / "sweep_plot.png")
    if plot is not None:
        text += f"\n![metric against the swept values]({plot.name})\n"
    (sweep_dir / "summary.md").write_text(text)
    per_object = per_object_markdown(sweep_dir, jobs)
    if per_object:
        (sweep_dir / "per_object.md").write_text(per_object)
    return jobs


class MultirunSummary(Callback):
    def on_multirun_end(self, config: DictConfig, **kwargs) -> None:
        sweep_dir = Path(config.hydra.sweep.dir)
        jobs = write_summary(sweep_dir)
        print(f"summary of {len(jobs)} jobs: {sweep_dir / 'summary.md'}")
        print((sweep_dir / "summary.md").read_text())
