"""The physics tables: a sweep's jobs as the strict table (planners x scene types) or, under
VGN's protocols, the VGN table (graspkit.tasks.sim.vgn_table), with failures by cause."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from graspkit.errors import GraspkitError

# GIGA (Jiang et al., RSS 2021) Table I: their planners, their objects, one side view with
# depth noise; GSR / DR in %. Not comparable object for object: printed beside ours as theirs.
PUBLISHED = {
    "GPD": {"packed": (35.4, 30.7), "pile": (17.7, 9.2)},
    "VGN": {"packed": (74.5, 79.2), "pile": (60.7, 44.0)},
    "GIGA": {"packed": (83.5, 84.3), "pile": (69.3, 49.8)},
    "GIGA (HR)": {"packed": (87.9, 86.0), "pile": (69.8, 51.1)},
}


def _pct(values: list[float | None]) -> str:
    """Mean ± std (%) over seeds; seeds where nothing was attempted have no GSR and are left out."""
    a = 100 * np.asarray([v for v in values if v is not None], float)
    if not len(a):
        return "no attempt"
    return f"{a.mean():.1f} ± {a.std():.1f}" if len(a) > 1 else f"{a.mean():.1f}"


def _order(planner: str):
    """Rows: the planners, then the sampling baseline, then the trivial ones."""
    return (planner in ("highest", "random"), "collision-checked" in planner, planner)


def table(jobs: list[dict]) -> str:
    """Markdown: one row per planner (pile and packed GSR / DR, single-object success; mean ±
    std over seeds), then GIGA's published rows, marked as theirs."""
    by = {}
    for j in jobs:
        by.setdefault(j["planner"], {}).setdefault(j["scene"], []).append(j)
    lines = ["| planner | packed GSR (%) | packed DR (%) | pile GSR (%) | pile DR (%) | single objects (%) | attempts |",
             "|---|---|---|---|---|---|---|"]
    for planner in sorted(by, key=_order):
        cells = []
        for scene in ("packed", "pile"):
            js = by[planner].get(scene, [])
            cells += [_pct([j["gsr"] for j in js]), _pct([j["dr"] for j in js])] if js else ["", ""]
        js = by[planner].get("single", [])  # objects lifted / trials (a trial with no grasp proposed fails)
        cells.append(_pct([j["dr"] for j in js]) if js else "")
        attempts = sum(j["attempts"] for s in by[planner].values() for j in s)
        lines.append(f"| {planner} | " + " | ".join(cells) + f" | {attempts} |")
    for name, row in PUBLISHED.items():
        lines.append(f"| {name} † | {row['packed'][0]} | {row['packed'][1]} | {row['pile'][0]} | {row['pile'][1]} | | |")
    return "\n".join(lines) + "\n\n† published: GIGA's Table I, their objects and side view.\n"


def causes_table(jobs: list[dict]) -> str:
    """Failures by cause, per planner (all scene types and seeds)."""
    from sim.gripper import CAUSES

    totals = {}
    for j in jobs:
        t = totals.setdefault(j["planner"], {})
        for cause, n in j.get("causes", {}).items():
            t[cause] = t.get(cause, 0) + n
    causes = [c for c in CAUSES if c != "success" and any(c in t for t in totals.values())]
    lines = ["| planner | " + " | ".join(causes) + " |", "|---|" + "---|" * len(causes)]
    for planner in sorted(totals, key=_order):
        lines.append(f"| {planner} | " + " | ".join(str(totals[planner].get(c, 0)) for c in causes) + " |")
    return "\n".join(lines) + "\n"


def collect(sweep: Path) -> list[dict]:
    jobs = [json.loads(p.read_text()) for p in sorted(Path(sweep).glob("**/metrics.json"))]
    return [j for j in jobs if "gsr" in j]


def write_summary(sweep: Path, jobs: list[dict] | None = None) -> Path:
    from graspkit.environment import reference_line

    sweep = Path(sweep)
    jobs = collect(sweep) if jobs is None else jobs
    if not jobs:
        raise GraspkitError(f"no benchmark jobs (metrics.json with gsr) under {sweep}")
    seconds = sum(j.get("seconds", 0) for j in jobs)
    recorded = [j["reference_gflops"] for j in jobs if "reference_gflops" in j]  # measured beside the jobs
    reference = (f"reference: 2048² fp32 matmul on 2 threads, {np.median(recorded):.0f} GFLOP/s (median of the "
                 f"{len(recorded)} jobs that recorded it)" if recorded else reference_line())
    footer = f"\n{len(jobs)} jobs, {seconds / 60:.1f} min of simulation in all; {reference}\n"
    if all(j.get("scene") == "tool" for j in jobs):  # the tool protocol (experiment=sim_tools): its own table
        from graspkit.tasks.sim.tools_table import tools_table

        text = tools_table(jobs)
        (sweep / "sim_readme.md").write_text(text + footer)
        (sweep / "sim_table.md").write_text(text + "\nFailures by cause (all jobs):\n\n" + causes_table(jobs) + footer)
        (sweep / "summary.json").write_text(json.dumps(jobs, indent=2, sort_keys=True) + "\n")
        return sweep / "sim_table.md"
    if all(j.get("tag") for j in jobs):  # an ablation sweep (experiment=edge_quirks): its own table
        from graspkit.tasks.sim.vgn_table import quirks_table

        (sweep / "sim_readme.md").write_text(quirks_table(jobs) + footer)
        (sweep / "sim_table.md").write_text(quirks_table(jobs) + "\nFailures by cause (all jobs):\n\n" + causes_table(jobs) + footer)
        (sweep / "summary.json").write_text(json.dumps(jobs, indent=2, sort_keys=True) + "\n")
        return sweep / "sim_table.md"
    if any(j.get("protocol", "strict") != "strict" for j in jobs):
        from graspkit.tasks.sim.vgn_table import vgn_table

        text = vgn_table(jobs) + "\nFailures by cause (all jobs):\n\n" + causes_table(jobs) + footer
        (sweep / "sim_table.md").write_text(text)
        (sweep / "sim_readme.md").write_text(vgn_table(jobs) + footer)
        (sweep / "summary.json").write_text(json.dumps(jobs, indent=2, sort_keys=True) + "\n")
        return sweep / "sim_table.md"
    text = table(jobs) + "\nFailures by cause (all scene types and seeds):\n\n" + causes_table(jobs) + footer
    (sweep / "sim_table.md").write_text(text)
    # the README's part: the table without the failures by cause (those stay in sim_table.md)
    (sweep / "sim_readme.md").write_text(table(jobs) + footer + "Failures by cause: the sweep's sim_table.md.\n")
    (sweep / "summary.json").write_text(json.dumps(jobs, indent=2, sort_keys=True) + "\n")
    return sweep / "sim_table.md"
