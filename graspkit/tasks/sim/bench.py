"""The physics benchmark's commands: run planners (exports or trivial baselines) through the
clutter-removal protocol (sim/protocol.py) and tabulate them.

    graspkit sim highest logs/sim_exports/ggcnn2/export --scenes pile packed single --rounds 10 --seeds 0 1
    python simulate.py planner=random scene=packed rounds=5          (one Hydra job)
    python simulate.py -m experiment=sim_grasp                        (the README's table)

A job is one planner on one scene type with one seed: `rounds` rounds of clutter removal (or,
for `single`, each mesh alone in `poses` random poses, one attempt each). It writes
`attempts.jsonl` (one line per attempt), `rounds.csv`, `metrics.json` and, with pictures, a
JPEG per attempt under `attempts/`.
"""

from __future__ import annotations

import argparse
import csv
import json
import time
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from graspkit import REPO_ROOT
from graspkit.errors import GraspkitError, OneLineArgumentParser
from sim.config import SimConfig

SCENES = ("pile", "packed", "single")
DEFAULT_CONFIG = REPO_ROOT / "conf" / "sim" / "default.yaml"
CACHE = REPO_ROOT / ".cache" / "sim"

# GIGA (Jiang et al., RSS 2021) Table I: their planners, their objects, one side view with
# depth noise; GSR / DR in %. Not comparable object for object: printed beside ours as theirs.
PUBLISHED = {
    "GPD": {"packed": (35.4, 30.7), "pile": (17.7, 9.2)},
    "VGN": {"packed": (74.5, 79.2), "pile": (60.7, 44.0)},
    "GIGA": {"packed": (83.5, 84.3), "pile": (69.3, 49.8)},
    "GIGA (HR)": {"packed": (87.9, 86.0), "pile": (69.8, 51.1)},
}


def read_sim_config(path: Path | None = None, overrides: dict | None = None) -> SimConfig:
    import yaml

    path = Path(path or DEFAULT_CONFIG)
    if not path.is_file():
        raise GraspkitError(f"sim config not found: {path}")
    body = yaml.safe_load(path.read_text()) or {}
    for section, values in (overrides or {}).items():
        body.setdefault(section, {}).update(values)
    return SimConfig.from_dict(body)


def mesh_set(cfg: SimConfig, meshes_dir: Path, which: str = "test", test_every: int = 4,
             names: list[str] | None = None) -> tuple[dict, list[str]]:
    """(the graspable assets of the train or test YCB families, the names left out as too wide)."""
    from perception.clutter import mesh_split
    from sim.objects import graspable, load_assets

    meshes_dir = Path(meshes_dir)
    found = sorted(p.stem for p in meshes_dir.glob("*.ply"))
    if not found:
        raise GraspkitError(f"no .ply meshes in {meshes_dir}")
    if names is None:
        if which not in ("train", "test"):
            raise GraspkitError(f"meshes must be train or test, not '{which}'")
        names = mesh_split(found, test_every)[which]
    assets = load_assets(meshes_dir, list(names), cfg.objects, CACHE)
    return graspable(assets, cfg.gripper.max_opening)


def object_set(cfg: SimConfig, scene: str, which: str, meshes_dir: Path, test_every: int = 4) -> tuple[dict, list[str]]:
    """The objects a job uses: under VGN's protocols VGN's URDF set for the scene type
    (data/vgn_objects/<packed|pile>/<train|test>), else graspkit's graspable YCB meshes."""
    if cfg.protocol.objects == "vgn":
        from sim.vgn import DATA, load_urdf_set

        if which not in ("train", "test"):
            raise GraspkitError(f"meshes must be train or test, not '{which}'")
        if scene not in ("packed", "pile"):
            raise GraspkitError(f"protocol {cfg.protocol.name} runs packed or pile scenes, not '{scene}' "
                                "(single objects: protocol=strict scene=single)")
        return load_urdf_set(DATA / scene / which), []
    return mesh_set(cfg, meshes_dir, which, test_every)


def run_job(planner, scene: str, seed: int, cfg: SimConfig, assets: dict, out: Path | None, rounds: int = 10,
            n_objects: int = 5, poses: int = 20, pictures: bool = True, reach=None, progress: bool = True) -> dict:
    """One planner on one scene type with one seed; returns its metrics (and writes them)."""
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
        plan = [(name, round_seed(seed, i * 1000 + j)) for i, name in enumerate(sorted(assets)) for j in range(poses)]
    else:
        plan = [(None, round_seed(seed, r)) for r in range(rounds)]
    summaries = []
    started = time.perf_counter()
    for name, s in tqdm(plan, desc=f"{planner.name} {scene} seed {seed}", unit="round", leave=False,
                        disable=None if progress else True):
        chosen = {name: assets[name]} if name is not None else assets
        summaries.append(run_round(chosen, planner, cfg, scene, s, 1 if scene == "single" else n_objects, recorder,
                                   reach=reach))
    seconds = time.perf_counter() - started
    from graspkit.environment import matmul_gflops

    metrics = {"planner": planner.name, "scene": scene, "seed": int(seed), "protocol": cfg.protocol.name,
               "view": planner.view, "rounds_run": len(plan), **summarize(recorder.rows),
               "seconds": round(seconds, 1), "reference_gflops": round(matmul_gflops(), 1)}  # the machine, beside its timings
    executed = [r for r in recorder.rows if r.get("executed")]
    if executed:
        metrics["exec_ms_median"] = float(np.median([r["exec_ms"] for r in executed]))
        metrics["plan_ms_median"] = float(np.median([r["plan_ms"] for r in recorder.rows if "plan_ms" in r]))
    if out is not None:
        with open(out / "rounds.csv", "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=["planner", "scene", "round_seed", "objects", "attempts", "successes",
                                                    "end", "left_out_of_workspace"])
            writer.writeheader()
            for row in summaries:
                writer.writerow({**row, "left_out_of_workspace": " ".join(row["left_out_of_workspace"])})
        (out / "metrics.json").write_text(json.dumps(metrics, indent=2, sort_keys=True) + "\n")
    return metrics


def load_reach(cfg: SimConfig):
    from perception.puma560 import Puma560Reach

    return Puma560Reach(cfg.arm.T_world_base(), cfg.arm.flange_offset, cfg.gripper.tcp_offset)


def top_down(cfg: SimConfig):
    from graspkit.tasks.sim.planners import TopDown

    t = cfg.top_down
    return TopDown(grasp_depth=t.grasp_depth, table_clearance=t.table_clearance, collision_check=t.collision_check,
                   finger_length=cfg.gripper.finger_length, max_opening=cfg.gripper.max_opening,
                   palm_above_tcp=cfg.gripper.tcp_offset - 0.05, workspace=cfg.world.workspace)


# ---------------------------------------------------------------------- the table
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


# ---------------------------------------------------------------------- the CLI
def main(argv=None) -> None:
    p = OneLineArgumentParser(prog="graspkit sim", description="Run grasp planners through simulated clutter removal "
                              "(PyBullet; the VGN/GIGA protocol) and print GSR / DR.")
    p.add_argument("planners", nargs="+", help="highest, random (random:8: 8 collision-checked samples), or export "
                   "folders (scene or grasp2d exports)")
    p.add_argument("--scenes", nargs="+", default=["pile", "packed"], choices=SCENES)
    p.add_argument("--rounds", type=int, default=10, help="rounds per scene type and seed")
    p.add_argument("--seeds", type=int, nargs="+", default=[0])
    p.add_argument("--objects", type=int, default=5, help="objects per round")
    p.add_argument("--poses", type=int, default=20, help="single: random poses per mesh")
    p.add_argument("--meshes", default="test", choices=("train", "test"), help="YCB families (default: the held-out test set)")
    p.add_argument("--meshes-dir", default=str(REPO_ROOT / "data" / "ycb_meshes"))
    p.add_argument("--config", default=None, help=f"sim settings YAML (default {DEFAULT_CONFIG.relative_to(REPO_ROOT)})")
    p.add_argument("--view", default=None, choices=("overhead", "side"), help="camera placement (default: the planner's)")
    p.add_argument("--noise", default=None, choices=("calibrated", "dex", "none"), help="depth noise model")
    p.add_argument("--puma560", action="store_true", help="execute only grasps the PUMA560 (sim.arm) can reach")
    p.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="override one sim setting, e.g. top_down.collision_check=false (repeatable)")
    p.add_argument("--out", default=None, help="folder for records and pictures (default logs/sim/cli/<time>)")
    p.add_argument("--no-pictures", action="store_true")
    args = p.parse_args(argv)
    for name, v in (("rounds", args.rounds), ("objects", args.objects), ("poses", args.poses)):
        if v < 1:
            raise GraspkitError(f"--{name} must be at least 1")
    overrides = {"camera": {"noise": args.noise}} if args.noise else {}
    for item in args.set:
        key, sep, value = item.partition("=")
        section, dot, name = key.partition(".")
        if not sep or not dot:
            raise GraspkitError(f"--set takes SECTION.KEY=VALUE, not '{item}'")
        import yaml

        overrides.setdefault(section, {})[name] = yaml.safe_load(value)
    cfg = read_sim_config(args.config, overrides)
    from graspkit.tasks.sim.planners import load_planner

    planners = [load_planner(spec, top_down(cfg)) for spec in args.planners]
    if args.view:
        for pl in planners:
            pl.view = args.view
    assets, left_out = mesh_set(cfg, Path(args.meshes_dir), args.meshes)
    if left_out:
        print(f"left out (no {cfg.gripper.max_opening * 100:.0f} cm opening holds them): {', '.join(left_out)}")
    out = Path(args.out) if args.out else REPO_ROOT / "logs" / "sim" / "cli" / time.strftime("%Y-%m-%d_%H-%M-%S")
    reach = load_reach(cfg) if args.puma560 else None
    jobs = []
    for k, pl in enumerate(planners):
        for scene in args.scenes:
            for seed in args.seeds:
                job_dir = out / f"{k}_{_slug(pl.name)}_{scene}_{seed}"
                m = run_job(pl, scene, seed, cfg, assets, job_dir, args.rounds, args.objects, args.poses,
                            not args.no_pictures, reach)
                jobs.append(m)
                print(one_line(m))
    path = write_summary(out, jobs)
    print(f"\n{path.read_text()}records: {out}")


def one_line(m: dict) -> str:
    gsr = "no attempt" if m["gsr"] is None else f"{100 * m['gsr']:.1f} %"
    line = (f"{m['planner']} {m.get('protocol', 'strict')} {m['scene']} ({m.get('view', '?')} view) seed {m['seed']}: "
            f"GSR {gsr}, DR {100 * m['dr']:.1f} % ({m['successes']}/{m['attempts']} grasps, {m['objects']} objects)")
    if m.get("lifted_share") is not None:
        line += f", {100 * m['lifted_share']:.0f} % of successes lifted 2 cm"
    if "plan_ms_median" in m:
        line += (f"; {m['plan_ms_median']:.0f} ms per plan, {m['exec_ms_median']:.0f} ms per execution "
                 f"(matmul reference {m.get('reference_gflops', 0):.0f} GFLOP/s)")
    return line


def _slug(name: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in name).strip("_")


# ---------------------------------------------------------------------- the Hydra job
def label_job(cfg, sim_cfg: SimConfig) -> float:
    """simulate.py mode=labels: one range of shards of a grasp-label folder (train meshes)."""
    from omegaconf import OmegaConf

    from sim.labels import LabelConfig, generate

    lab = OmegaConf.to_container(cfg.labels, resolve=True)
    lc = LabelConfig.from_dict(lab.get("settings"))
    only = lab.get("only")
    if only:
        from perception.clutter import mesh_split

        train = mesh_split([p.stem for p in Path(cfg.meshes_dir).glob("*.ply")], int(cfg.test_every))["train"]
        if any(n not in train for n in only):
            raise GraspkitError(f"labels.only takes train meshes, not {[n for n in only if n not in train]}")
    assets, _ = mesh_set(sim_cfg, Path(cfg.meshes_dir), "train", int(cfg.test_every), names=list(only) if only else None)
    first, n = int(lab["first"]), int(lab["shards"])
    manifest = generate(Path(lab["folder"]), range(first, first + n), Path(cfg.meshes_dir), sorted(assets), sim_cfg, lc,
                        top_down(sim_cfg), int(lab.get("seed", 0)), int(lab.get("jobs", 2)), CACHE)
    return float(len(manifest["shards"]))


def make_planner(cfg, sim_cfg: SimConfig):
    """The job's planner: a name, a key of `planners`, an import path, an export folder, or a
    planner config with `_target_` (instantiated by Hydra); `view` overrides the one it works from."""
    from omegaconf import DictConfig

    from graspkit.tasks.sim.planners import check_planner, load_planner

    spec = cfg.planner
    if isinstance(spec, str) and cfg.get("planners") and spec in cfg.planners:
        spec = cfg.planners[spec]
    if isinstance(spec, DictConfig):
        if "_target_" not in spec:
            raise GraspkitError("a planner config needs a _target_ (an import path to the planner's class)")
        from hydra.utils import instantiate

        planner = check_planner(instantiate(spec), str(spec._target_))
    else:
        planner = load_planner(str(spec), top_down(sim_cfg))
    if cfg.get("view"):
        from sim.camera import VIEWS

        if cfg.view not in VIEWS:
            raise GraspkitError(f"unknown view '{cfg.view}' ({', '.join(VIEWS)})")
        planner.view = str(cfg.view)
    return planner


def hydra_job(cfg) -> float:
    """simulate.py: one planner, one scene type, one seed, into the Hydra run folder."""
    from omegaconf import OmegaConf

    section = OmegaConf.to_container(cfg.sim, resolve=True)
    sim_cfg = SimConfig.from_dict(section)
    if cfg.get("mode", "benchmark") == "labels":
        return label_job(cfg, sim_cfg)
    if cfg.get("mode", "benchmark") != "benchmark":
        raise GraspkitError(f"mode must be benchmark or labels, not {cfg.mode!r}")
    planner = make_planner(cfg, sim_cfg)
    assets, left_out = object_set(sim_cfg, str(cfg.scene), str(cfg.meshes), Path(cfg.meshes_dir), int(cfg.test_every))
    out = Path(cfg.paths.output_dir)
    metrics = run_job(planner, str(cfg.scene), int(cfg.seed), sim_cfg, assets, out, int(cfg.rounds), int(cfg.objects),
                      int(cfg.poses), bool(cfg.pictures), load_reach(sim_cfg) if cfg.get("puma560") else None)
    from graspkit.environment import environment

    metrics["left_out"] = left_out
    metrics["meshes"] = sorted(assets)
    metrics["object_set"] = (f"vgn {cfg.scene}/{cfg.meshes}" if sim_cfg.protocol.objects == "vgn"
                             else f"ycb {cfg.meshes}")
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2, sort_keys=True) + "\n")
    (out / "environment.json").write_text(json.dumps(environment(), indent=2, sort_keys=True) + "\n")
    print(one_line(metrics))
    return float(metrics["gsr"] or 0.0)


if __name__ == "__main__":
    from graspkit.errors import run_cli

    run_cli(main)


try:
    from hydra.experimental.callback import Callback
except ImportError:  # pragma: no cover - hydra is a dependency
    Callback = object


class SimSummary(Callback):
    """At the end of a simulate.py multirun: sim_table.md and summary.json in the sweep folder."""

    def on_multirun_end(self, config, **kwargs) -> None:
        if config.get("mode", "benchmark") != "benchmark":  # label jobs write their manifest, not a table
            return
        try:
            path = write_summary(Path(config.hydra.sweep.dir))
        except GraspkitError as exc:
            print(f"no summary: {exc}")
            return
        print(path.read_text())
