"""Write a paper experiment's table into docs/results.md (never typed by hand; the README links there).

    python scripts/readme_results.py text logs/paper_text
    python scripts/readme_results.py scene_clutter logs/scene_clutter_v1   (a single run's table)
    python scripts/readme_results.py shape3d docs/results/shape3d.json     (again, from the saved record)
    python scripts/readme_results.py int8 RUN [RUN ...]   (runs with evaluate_variants=[int8]: fp32 beside int8)
    python scripts/readme_results.py sim_vgn logs/sim_vgn_net docs/results/sim_vgn.json
                                  (a physics sweep's jobs joined with an earlier sweep's committed ones)
replaces the block between <!-- results:text:start --> and <!-- results:text:end --> with the
sweep's summary table (ours beside the paper's, from its summary.json), a line naming the
command, and the task's comparison lines (its runner's `readme_comparisons`). Per-category
tables stay in the sweep's summary.md.
"""

import importlib
import json
import sys
from pathlib import Path

from graspkit import registry


ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "docs" / "results"  # each README table's jobs, so a table can be rewritten without its logs


def comparisons(task: str, jobs: list[dict]) -> list[str]:
    """The task's lines under its table (its runner's `readme_comparisons`, if it has one)."""
    module = importlib.import_module(registry.get(task).runner)
    fn = getattr(module, "readme_comparisons", None)
    return fn(jobs) if fn is not None else []


# experiments whose folder holds the README's table as it stands: experiment -> (table file, command)
SINGLE_RUNS = {"scene_clutter": ("clutter.md", "python train.py experiment=scene_clutter hydra.run.dir=logs/{run}"),
               "sim_grasp": ("sim_readme.md", "python simulate.py -m experiment=sim_grasp hydra.sweep.dir=logs/{run}"),
               "sim_vgn": ("sim_readme.md", "python simulate.py -m experiment=sim_vgn hydra.sweep.dir=logs/{run}"),
               "edge_quirks": ("sim_readme.md", "python simulate.py -m experiment=edge_quirks hydra.sweep.dir=logs/{run}"),
               "sim_tools": ("sim_readme.md", "python simulate.py -m experiment=sim_tools hydra.sweep.dir=logs/{run}")}


def run_command(run: Path, default: str) -> str:
    """The command a sweep ran, from the overrides its multirun.yaml records (else `default`)."""
    import yaml

    saved = run / "multirun.yaml"
    if not saved.is_file():
        return default
    task = (yaml.safe_load(saved.read_text()).get("hydra") or {}).get("overrides", {}).get("task") or []
    quoted = [f"'{t}'" if any(c in t for c in ",()[] ") else t for t in task]
    return "python simulate.py -m " + " ".join(quoted + [f"hydra.sweep.dir=logs/{run.name}"])


RECORDED = {"edge_quirks"}  # records' tables whose jobs are also kept in docs/results/

# single runs whose block lives in an experiment record rather than the README
DOCS = {"scene_clutter": ROOT / "docs" / "experiments" / "scene.md",
        "grasp2d_pretraining": ROOT / "docs" / "experiments" / "grasp2d.md",
        "edge_quirks": ROOT / "docs" / "experiments" / "sim.md"}


def single_run(name: str, run: Path, readme: Path | None = None, joined: str = "", sources: str = "") -> None:
    file, command = SINGLE_RUNS[name]
    readme = readme or DOCS.get(name)
    command = command.format(run=run.name)
    if name in ("sim_vgn", "edge_quirks", "sim_tools"):
        command = run_command(run, command)
    if joined:
        command += f"`, beside the earlier jobs of `{joined}"
    table = run / file
    if not table.is_file():
        sys.exit(f"error: {table} not found (run {command} first)")
    block = (f"<!-- results:{name}:start -->\n"
             f"Produced by `{command}` (written here by "
             f"`python scripts/readme_results.py {name} logs/{run.name}{' ' + sources if sources else ''}`).\n\n"
             f"{table.read_text()}<!-- results:{name}:end -->")
    replace_block(name, block, readme)
    if (readme is None or name in RECORDED) and (run / "summary.json").is_file():  # the table's jobs, kept beside the others
        RESULTS.mkdir(parents=True, exist_ok=True)
        (RESULTS / f"{name}.json").write_text(relative((run / "summary.json").read_text()))
    if name == "sim_vgn" and (run / "summary.json").is_file():
        from graspkit.tasks.sim.vgn_table import vgn_headline

        write_headline(name, vgn_headline(json.loads((run / "summary.json").read_text())) + " [Full table](docs/results.md).")
    print(f"{(readme or RESULTS_DOC).name}: {name} results from {run}")


def table(task: str, jobs: list[dict]) -> str:
    """The task's README table (its runner's README_COLUMNS; every metric of every job without)."""
    from graspkit.hydra_callbacks import summary_markdown
    from graspkit.report import readme_table

    module = importlib.import_module(registry.get(task).runner)
    columns = getattr(module, "README_COLUMNS", None)
    if not columns:
        return summary_markdown(jobs)
    variant, label = getattr(module, "README_VARIANT", (None, "{}"))
    return readme_table(jobs, columns, variant, label)


def lock_caption(jobs: list[dict]) -> str:
    from graspkit.environment import describe

    envs = {json.dumps(j.get("environment"), sort_keys=True) for j in jobs}
    return describe(jobs[0].get("environment")) if len(envs) == 1 else "several environments (see summary.json)"


# blocks of DOCS whose table also goes into the README (without the per-fold lines)
ALSO_IN_README = {"grasp2d_pretraining"}

# README tables of a task made by another experiment than paper_<task>: name -> (task, experiment)
TABLES = {"grasp2d_pretraining": ("grasp2d", "grasp2d_pretraining")}


def join_sweeps(sweep: Path, earlier: list[str]) -> str:
    """A physics sweep's jobs and those of earlier sweeps (their folders or committed summary.json
    records), written as one summary into `sweep` (a job of the sweep replaces an earlier one of the
    same planner, protocol, cell and seed); returns the earlier sweeps' commands, for the caption."""
    from graspkit.tasks.sim.tables import collect, write_summary

    key = lambda j: (j["planner"], j.get("protocol"), j.get("view"), j["scene"], j.get("seed"), j.get("tag"))  # noqa: E731
    jobs = {key(j): j for j in collect(sweep)}
    notes = []
    for src in map(Path, earlier):
        if not src.exists():
            sys.exit(f"error: {src} not found (a sweep folder or its summary.json record)")
        old = json.loads(src.read_text()) if src.suffix == ".json" else collect(src)
        old = old["jobs"] if isinstance(old, dict) else old
        jobs = {**{key(j): j for j in old}, **jobs}
        notes.append(src.as_posix() if src.suffix == ".json" else run_command(src, src.as_posix()))
    write_summary(sweep, list(jobs.values()))
    return "`, `".join(notes)


def main(task: str, sweep_dir: str, *earlier: str) -> None:
    sweep = Path(sweep_dir)
    if earlier:
        if task not in ("sim_vgn", "edge_quirks") or sweep.suffix == ".json":
            sys.exit("error: earlier sweeps join only a physics sweep folder (readme_results.py sim_vgn RUN RECORD ...)")
        joined = join_sweeps(sweep, list(earlier))
        return single_run(task, sweep, joined=joined, sources=" ".join(earlier))
    if task == "sim_vgn" and sweep.suffix == ".json":  # the README's line again from the committed record
        from graspkit.tasks.sim.vgn_table import vgn_headline

        return write_headline(task, vgn_headline(json.loads(sweep.read_text())) + " [Full table](docs/results.md).")
    if task in SINGLE_RUNS:
        return single_run(task, sweep)
    name, (task, experiment) = task, TABLES.get(task, (task, f"paper_{task}"))
    record = RESULTS / f"{name}.json"
    if sweep.suffix == ".json":  # the table again from its committed record (docs/results/)
        saved = json.loads(sweep.read_text())
        jobs, sweep = saved["jobs"], Path(saved["sweep"])
    elif (sweep / "summary.json").is_file():
        jobs = json.loads((sweep / "summary.json").read_text())
        record.parent.mkdir(parents=True, exist_ok=True)
        record.write_text(relative(json.dumps({"sweep": f"logs/{sweep.name}", "jobs": jobs}, indent=1, ensure_ascii=False)) + "\n")
    else:
        sys.exit(f"error: {sweep}/summary.json not found (run the multirun first)")
    seconds = sum(j["metrics"].get("time/cv_seconds", 0) for j in jobs)
    extra = comparisons(task, jobs)
    command = f"python train.py -m experiment={experiment} hydra.sweep.dir=logs/{sweep.name}"
    block = (
        f"<!-- results:{name}:start -->\n"
        f"Produced by `{command}` "
        f"(written here by `python scripts/readme_results.py {name} logs/{sweep.name}`; "
        f"{registry.get(task).protocol}; protocol time {seconds / 60:.1f} min; {lock_caption(jobs)}). "
        f"Every job's figures: the sweep's summary.md.\n\n"
        + ("\n".join(extra) + "\n\n" if extra else "")
        + table(task, jobs)
        + f"<!-- results:{name}:end -->"
    )
    replace_block(name, block, DOCS.get(name))
    if name == task:  # a paper table: its headline in the README
        write_headline(name, f"Ours against the paper, {headline(task, jobs)} [Full table](docs/results.md).")
    if name in ALSO_IN_README:  # the table alone in the README, the full block in its record
        replace_block(name, f"<!-- results:{name}:start -->\nProduced by `{command}` (details: "
                            f"[{DOCS[name].name}]({DOCS[name].relative_to(ROOT).as_posix()})).\n\n"
                            f"{table(task, jobs)}<!-- results:{name}:end -->")
    record_environment(name, command, jobs)
    print(f"{RESULTS_DOC.name}: {name} results from {sweep}")


def record_environment(task: str, command: str, jobs: list[dict], doc: Path | None = None) -> None:
    """docs/environment.md: one line per README table, the lock and versions it ran on."""
    from graspkit.environment import describe

    doc = doc or ROOT / "docs" / "environment.md"
    env = jobs[0].get("environment") or {}
    row = (f"| {task} | `{command}` | {env.get('lock') or '—'} | " + describe(env or None) + " |")
    text = doc.read_text() if doc.is_file() else ""
    start, end = "<!-- tables:start -->", "<!-- tables:end -->"
    if start not in text:
        sys.exit(f"error: {doc} has no {start} ... {end} block")
    head, rest = text.split(start, 1)
    body, tail = rest.split(end, 1)
    rows = [r for r in body.strip().splitlines()[2:] if not r.startswith(f"| {task} |")]
    lines = ["| table | command | lock | environment |", "|---|---|---|---|"] + sorted(rows + [row])
    doc.write_text(head + start + "\n" + "\n".join(lines) + "\n" + end + tail)


def relative(text: str) -> str:
    """Paths into this checkout written relative to the repository (no machine's path in a record)."""
    return text.replace(str(ROOT) + "/", "")


RESULTS_DOC = ROOT / "docs" / "results.md"  # the full tables; the README links to them
README = ROOT / "README.md"  # one generated headline line per table


def headline(task: str, jobs: list[dict]) -> str:
    """The README's line for a paper table: every column of the task runner's README_COLUMNS that
    has a published figure, each model with one, ours beside the paper's; for the first column
    also the best model here."""
    from graspkit.report import Column

    module = importlib.import_module(registry.get(task).runner)
    columns = getattr(module, "README_COLUMNS", None) or [Column(jobs[0]["optimized_metric"].removesuffix("_mean"), "")]
    several = len({j.get("data") for j in jobs}) > 1

    def name(key):
        return key[0] + (f" on {key[1]}" if key[1] else "")

    sentences = []
    for n, col in enumerate(columns):
        seen, rows = set(), []
        for j in jobs:  # a model's first job (one row per model, and per dataset where there are several)
            key = (j["model"], j.get("data") if several else None)
            mean = j["metrics"].get(col.metric + "_mean")
            if key in seen or mean is None:
                continue
            seen.add(key)
            rows.append((key, mean * col.scale, (j.get("paper") or {}).get(col.metric + "_mean")))
        fmt = f".{col.digits}f"
        parts = [f"{name(k)} {v:{fmt}} (paper {p * col.scale:{fmt}})" for k, v, p in rows if p is not None]
        if not parts:
            continue
        if n == 0:
            lower = any(w in col.metric for w in ("error", "_fp", "_fn", "loss"))
            best = (min if lower else max)(rows, key=lambda r: r[1])
            if all(best[0] != k for k, _, p in rows if p is not None):
                parts.append(f"best here {name(best[0])} {best[1]:{fmt}}")
        sentences.append(f"{col.header or col.metric}: " + "; ".join(parts) + ".")
    return " ".join(sentences)


def write_headline(name: str, line: str, readme: Path | None = None) -> None:
    """`line` between README.md's <!-- headline:NAME:start --> and <!-- headline:NAME:end --> markers."""
    start, end = f"<!-- headline:{name}:start -->", f"<!-- headline:{name}:end -->"
    _between(readme or README, start, end, start + relative(line) + end)


def replace_block(name: str, block: str, readme: Path | None = None) -> None:
    """Put `block` (which starts and ends with the markers) between the markers for `name` in
    docs/results.md (or `readme`), with this checkout's paths written relative to the repository."""
    _between(readme or RESULTS_DOC, f"<!-- results:{name}:start -->", f"<!-- results:{name}:end -->", relative(block))


def _between(doc: Path, start: str, end: str, text: str) -> None:
    """Replace `start` ... `end` (markers included) in `doc` by `text`."""
    body = doc.read_text()
    if start not in body or end not in body:
        sys.exit(f"error: {doc.name} has no {start} ... {end} block")
    head, rest = body.split(start, 1)
    _, tail = rest.split(end, 1)
    doc.write_text(head + text + tail)


INT8_DOC = ROOT / "docs" / "experiments" / "quantization.md"
INT8_MAX_LOSS = 0.5  # points of the headline metric an INT8 default may cost


def int8_table(runs: list[str], doc: Path | None = None) -> str:
    """The fp32/int8 table of runs made with evaluate_variants=[int8]: each run's headline metric
    (its optimized_metric) and the same splits' nets through their INT8 models."""
    from omegaconf import OmegaConf

    rows = ["| task | model | metric | fp32 | int8 | cost (points) | default | fp32 without TTA | command |",
            "|---|---|---|---|---|---|---|---|---|"]
    for run in map(Path, runs):
        metrics_file, cfg_file = run / "metrics.json", run / ".hydra" / "config.yaml"
        if not (metrics_file.is_file() and cfg_file.is_file()):
            sys.exit(f"error: {run} is not a finished train.py run (metrics.json, .hydra/config.yaml)")
        metrics, cfg = json.loads(metrics_file.read_text()), OmegaConf.load(cfg_file)
        name = str(cfg.task.optimized_metric)
        if f"int8/{name}" not in metrics:
            sys.exit(f"error: {run} has no int8/{name} (run it with evaluate_variants=[int8])")
        fp32, int8 = float(metrics[name]), float(metrics[f"int8/{name}"])
        lower_better = any(w in name for w in ("err", "fpfn", "loss"))
        scale = 1.0 if lower_better else 100.0  # accuracies in points, error rates already in %
        cost = (int8 - fp32) * scale if lower_better else (fp32 - int8) * scale
        overrides = OmegaConf.load(run / ".hydra" / "overrides.yaml") if (run / ".hydra" / "overrides.yaml").is_file() else []
        command = "python train.py " + " ".join(str(o) for o in overrides if not str(o).startswith("hydra.run.dir"))
        rows.append(f"| {cfg.task.name} | {cfg.model.name} | {name} | {fp32:.4g} | {int8:.4g} | {cost:+.2f} | "
                    f"{'int8' if cost <= INT8_MAX_LOSS else 'fp32'} | "
                    f"{format(metrics[f'no_tta/{name}'], '.4g') if f'no_tta/{name}' in metrics else '—'} | `{command}` |")
    listed = " ".join(f"logs/{Path(r).name}" for r in runs)
    block = (f"<!-- results:int8:start -->\nWritten by `python scripts/readme_results.py int8 {listed}`; a cost of at "
             f"most {INT8_MAX_LOSS} points makes int8 the default.\n\n" + "\n".join(rows) + "\n<!-- results:int8:end -->")
    replace_block("int8", block, doc or INT8_DOC)
    print(f"{(doc or INT8_DOC).name}: int8 table from {len(runs)} run(s)")
    return block


HELDOUT_6D = [("eval/grasps", "held-out grasps", "{:.0f}"), ("eval/ap", "AP, VGN's rule", "{:.3f}"),
              ("eval/accuracy", "accuracy, VGN's rule", "{:.3f}"), ("eval/brier", "Brier, VGN's rule", "{:.3f}"),
              ("eval/strict_ap", "AP, strict rule", "{:.3f}"), ("eval/strict_brier", "Brier, strict rule", "{:.3f}"),
              ("eval/cause_accuracy", "failure-cause accuracy", "{:.3f}"), ("train/grasps", "train grasps", "{:.0f}")]


def grasp6d_heldout(runs: list[str]) -> None:
    """docs/results.md's grasp6d block: each single run's held-out figures (a split by scene of the
    physics labels), from its metrics.json, or again from the committed record docs/results/grasp6d.json."""
    record = RESULTS / "grasp6d.json"
    if len(runs) == 1 and runs[0].endswith(".json"):
        jobs = json.loads(Path(runs[0]).read_text())
    else:
        jobs = []
        for run in map(Path, runs):
            if not (run / "metrics.json").is_file():
                sys.exit(f"error: {run}/metrics.json not found (python train.py experiment=grasp6d_scorer first)")
            cfg = (run / ".hydra" / "overrides.yaml")
            overrides = cfg.read_text().split("\n") if cfg.is_file() else []
            command = "python train.py " + " ".join(o.removeprefix("- ") for o in overrides if o.strip()) + \
                      f" hydra.run.dir=logs/{run.name}"
            metrics = json.loads((run / "metrics.json").read_text())
            meta = json.loads((run / "export" / "model.json").read_text()) if (run / "export" / "model.json").is_file() else {}
            jobs.append({"run": f"logs/{run.name}", "command": command, "model": meta.get("model", "?"),
                         "metrics": {k: metrics.get(k) for k, _, _ in HELDOUT_6D}})
        record.write_text(json.dumps(jobs, indent=1) + "\n")
    head = ["model", *[label for _, label, _ in HELDOUT_6D], "command"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for j in jobs:
        cells = [j["model"]] + ["" if j["metrics"].get(k) is None else f.format(j["metrics"][k]) for k, _, f in HELDOUT_6D]
        lines.append("| " + " | ".join(cells + [f"`{j['command']}`"]) + " |")
    block = ("<!-- results:grasp6d:start -->\n"
             f"Written here by `python scripts/readme_results.py grasp6d {' '.join(runs)}` (the record: docs/results/grasp6d.json). "
             "Held out: the physics labels' scenes split 90 / 10 by scene (data/grasp6d/labels*); AP of the score against "
             "the executed outcome under each rule.\n\n" + "\n".join(lines) + "\n<!-- results:grasp6d:end -->")
    replace_block("grasp6d", block)
    print(f"{RESULTS_DOC.name}: grasp6d held-out results from {', '.join(runs)}")


if __name__ == "__main__":
    if len(sys.argv) >= 3 and sys.argv[1] == "int8":
        int8_table(sys.argv[2:])
        sys.exit(0)
    if len(sys.argv) >= 3 and sys.argv[1] == "grasp6d":
        grasp6d_heldout(sys.argv[2:])
        sys.exit(0)
    if len(sys.argv) < 3:
        sys.exit("usage: readme_results.py TASK SWEEP_DIR [EARLIER_SWEEP ...]")
    main(*sys.argv[1:])
