"""One physics job: a planner on one scene type with one seed, `rounds` rounds of clutter
removal (or, for `single`, each mesh alone in `poses` random poses, one attempt each). It writes
`attempts.jsonl` (one line per attempt), `rounds.csv`, `metrics.json` and, with pictures, a JPEG
per attempt under `attempts/`."""

from __future__ import annotations

import csv
import json
import time
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from graspkit.errors import GraspkitError
from sim.config import SimConfig

SCENES = ("pile", "packed", "single", "tool")


def run_job(planner, scene: str, seed: int, cfg: SimConfig, assets: dict, out: Path | None, rounds: int = 10,
            n_objects: int = 5, poses: int = 20, pictures: bool = True, reach=None,
            progress: bool = True) -> tuple[dict, list[dict], list[dict]]:
    """One planner on one scene type with one seed; returns (metrics, attempt records, round
    summaries), and writes them into `out`."""
    from sim.protocol import Recorder, round_seed, run_round, summarize

    if scene not in SCENES:
        raise GraspkitError(f"unknown scene type '{scene}' ({', '.join(SCENES)})")
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "attempts.jsonl").unlink(missing_ok=True)
    recorder = Recorder(None if out is None else out / "attempts.jsonl",
                        (out / "attempts") if (out is not None and pictures) else None)
    if scene == "single":
        plan = [(name, round_seed(seed, i * 1000 + j), None) for i, name in enumerate(sorted(assets)) for j in range(poses)]
    elif scene == "tool":  # each tool in `poses` seeded poses, each pose once per task (the same pose for both)
        from sim.tools import TASKS

        from sim.worlds import world_kind

        kind = world_kind(cfg)
        plan = [(name, round_seed(seed, i * 1000 + j), task) for i, name in enumerate(sorted(assets))
                for j in range(poses) for task in TASKS if kind.rounds(assets[name], task)]
    else:
        plan = [(None, round_seed(seed, r), None) for r in range(rounds)]
    summaries = []
    started = time.perf_counter()
    for name, s, task in tqdm(plan, desc=f"{planner.name} {scene} seed {seed}", unit="round", leave=False,
                              disable=None if progress else True):
        chosen = {name: assets[name]} if name is not None else assets
        summaries.append(run_round(chosen, planner, cfg, scene, s, 1 if scene in ("single", "tool") else n_objects,
                                   recorder, reach=reach, task=task))
    seconds = time.perf_counter() - started
    from graspkit.environment import matmul_gflops

    metrics = {"planner": planner.name, "scene": scene, "seed": int(seed), "protocol": cfg.protocol.name,
               "view": planner.view, "rounds_run": len(plan), **summarize(recorder.rows),
               **({"poses": int(poses)} if scene in ("single", "tool") else {}),
               "seconds": round(seconds, 1), "reference_gflops": round(matmul_gflops(), 1)}  # the machine, beside its timings
    if scene == "tool":
        metrics.update(task_metrics(recorder.rows))
    executed = [r for r in recorder.rows if r.get("executed")]
    if executed:
        metrics["exec_ms_median"] = float(np.median([r["exec_ms"] for r in executed]))
        metrics["plan_ms_median"] = float(np.median([r["plan_ms"] for r in recorder.rows if "plan_ms" in r]))
        metrics["plan_ms_p95"] = float(np.percentile([r["plan_ms"] for r in recorder.rows if "plan_ms" in r], 95))
    if out is not None:
        with open(out / "rounds.csv", "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=["planner", "scene", "round_seed", "objects", "attempts", "successes",
                                                    "end", "left_out_of_workspace", "views_without_grasp"])
            writer.writeheader()
            for row in summaries:
                writer.writerow({**row, "left_out_of_workspace": " ".join(row["left_out_of_workspace"])})
        (out / "metrics.json").write_text(json.dumps(metrics, indent=2, sort_keys=True) + "\n")
    return metrics, recorder.rows, summaries


def task_metrics(rows: list[dict]) -> dict:
    """The tool protocol's figures: per task (use, handover) and per tool and task, the shares of
    attempts whose grasp held the right part, lifted the tool, and both (success). A view without
    a grasp counts as an attempt that did none of them."""
    from sim.tools import TASKS

    def shares(rs):
        n = len(rs)
        return {"attempts": n, **{k: (sum(bool(r.get(k)) for r in rs) / n if n else None)
                                  for k in ("right_part", "lifted", "success")}}

    rows = [r for r in rows if r.get("task")]
    out = {task: shares([r for r in rows if r["task"] == task]) for task in TASKS}
    tools = sorted({r["objects_placed"][0] for r in rows})
    out["tools"] = {t: {task: shares([r for r in rows if r["task"] == task and r["objects_placed"][0] == t]) for task in TASKS}
                    for t in tools}
    return out


def one_line(m: dict) -> str:
    if "use" in m and "handover" in m:  # the tool protocol
        parts = [f"{t}: right part {100 * (m[t]['right_part'] or 0):.0f} %, lifted {100 * (m[t]['lifted'] or 0):.0f} %, "
                 f"success {100 * (m[t]['success'] or 0):.0f} % of {m[t]['attempts']}" for t in ("use", "handover")]
        return f"{m['planner']} {m.get('protocol')} tools seed {m['seed']}: " + "; ".join(parts)
    gsr = "no attempt" if m["gsr"] is None else f"{100 * m['gsr']:.1f} %"
    line = (f"{m['planner']} {m.get('protocol', 'strict')} {m['scene']} ({m.get('view', '?')} view) seed {m['seed']}: "
            f"GSR {gsr}, DR {100 * m['dr']:.1f} % ({m['successes']}/{m['attempts']} grasps, {m['objects']} objects)")
    if m.get("lifted_share") is not None:
        line += f", {100 * m['lifted_share']:.0f} % of successes lifted 2 cm"
    if "plan_ms_median" in m:
        line += (f"; {m['plan_ms_median']:.0f} ms per plan, {m['exec_ms_median']:.0f} ms per execution "
                 f"(matmul reference {m.get('reference_gflops', 0):.0f} GFLOP/s)")
    return line
