"""The task-oriented tool table (python simulate.py -m experiment=sim_tools): per planner the share of
attempts that held the right part, lifted the tool, and both, for use and for handover; then per
tool; the anchors' published figures beside it, marked as real-robot figures, not like-for-like."""

from __future__ import annotations

import numpy as np

TASKS = ("use", "handover")
KEYS = (("right_part", "right part"), ("lifted", "lifted"), ("success", "success"))
# published task-oriented grasping figures: measured on real robots or on image labels, theirs
ANCHORS = [("LERF-TOGO †", "real robot: the right part 81 %, the task's grasp 69 % (LERF-TOGO, CoRL 2023)"),
           ("GraspMolmo †", "real robot: 70 % on real tasks (GraspMolmo, 2025)"),
           ("GCNGrasp †", "TaskGrasp labels: mAP, no execution (Murali et al., CoRL 2020)")]


def _pct(js: list[dict], task: str, key: str, tool: str | None = None) -> str:
    vals, n = [], 0
    for j in js:
        block = (j.get("tools") or {}).get(tool, {}).get(task) if tool else j.get(task)
        if block and block.get(key) is not None and block.get("attempts"):
            vals.append(block[key] * block["attempts"])
            n += block["attempts"]
    return f"{100 * sum(vals) / n:.0f}" if n else ""


def tools_table(jobs: list[dict]) -> str:
    jobs = [j for j in jobs if j.get("scene") == "tool"]
    planners = sorted({j["planner"] for j in jobs}, key=lambda p: (not p.startswith("oracle"), p))
    head = ["planner"] + [f"{t} {label}" for t in TASKS for _, label in KEYS] + ["attempts"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for p in planners:
        js = [j for j in jobs if j["planner"] == p]
        attempts = sum(j[t]["attempts"] for j in js for t in TASKS)
        lines.append("| " + " | ".join([p] + [_pct(js, t, k) for t in TASKS for k, _ in KEYS] + [str(attempts)]) + " |")
    for name, figure in ANCHORS:
        lines.append("| " + " | ".join([name, figure] + [""] * (len(head) - 2)) + " |")
    tools = sorted({t for j in jobs for t in (j.get("tools") or {})})
    out = "\n".join(lines) + (
        "\n\nShares (%) of attempts; each of the 14 real tools (data/workshop_tools) in "
        f"{jobs[0].get('poses', 'N') if jobs else 'N'} seeded stable poses per task, the same pose for "
        "use and for handover (the measuring tape has no handover region). *right part*: every finger contact after "
        "closing lies, within 1 cm, on the task's region; *lifted*: the tool's centre of mass rose 5 cm and it stayed "
        "between the fingers through a 2 s hold; *success*: both. † published figures of other systems, measured on "
        "real robots or image labels: theirs, not like-for-like.\n\nPer tool, success % (use / handover):\n\n")
    head = ["tool"] + planners
    rows = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for tool in tools:
        cells = [tool]
        for p in planners:
            js = [j for j in jobs if j["planner"] == p]
            cells.append(" / ".join(_pct(js, t, "success", tool) or "–" for t in TASKS))
        rows.append("| " + " | ".join(cells) + " |")
    return out + "\n".join(rows) + "\n"
