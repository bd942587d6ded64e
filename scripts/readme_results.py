"""Write a paper experiment's table into the README (never typed by hand).

    python scripts/readme_results.py text logs/paper_text
    python scripts/readme_results.py scene_clutter logs/scene_clutter_v1   (a single run's table)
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


def comparisons(task: str, jobs: list[dict]) -> list[str]:
    """The task's lines under its table (its runner's `readme_comparisons`, if it has one)."""
    module = importlib.import_module(registry.get(task).runner)
    fn = getattr(module, "readme_comparisons", None)
    return fn(jobs) if fn is not None else []


# single-run experiments whose run folder holds the README's table: experiment -> table file
SINGLE_RUNS = {"scene_clutter": "clutter.md"}


def single_run(name: str, run: Path, readme: Path | None = None) -> None:
    table = run / SINGLE_RUNS[name]
    if not table.is_file():
        sys.exit(f"error: {table} not found (run python train.py experiment={name} hydra.run.dir={run} first)")
    block = (f"<!-- results:{name}:start -->\n"
             f"Produced by `python train.py experiment={name} hydra.run.dir=logs/{run.name}` (written here by "
             f"`python scripts/readme_results.py {name} logs/{run.name}`).\n\n"
             f"{table.read_text()}<!-- results:{name}:end -->")
    replace_block(name, block, readme)
    print(f"README.md: {name} results from {run}")


def main(task: str, sweep_dir: str) -> None:
    sweep = Path(sweep_dir)
    if task in SINGLE_RUNS:
        return single_run(task, sweep)
    if not (sweep / "summary.json").is_file():
        sys.exit(f"error: {sweep}/summary.json not found (run the multirun first)")
    from graspkit.hydra_callbacks import summary_markdown

    jobs = json.loads((sweep / "summary.json").read_text())
    summary = summary_markdown(jobs)
    seconds = sum(j["metrics"].get("time/cv_seconds", 0) for j in jobs)
    extra = comparisons(task, jobs)
    block = (
        f"<!-- results:{task}:start -->\n"
        f"Produced by `python train.py -m experiment=paper_{task} hydra.sweep.dir=logs/{sweep.name}` "
        f"(written here by `python scripts/readme_results.py {task} logs/{sweep.name}`; "
        f"{registry.get(task).protocol}; protocol time {seconds / 60:.1f} min on this machine).\n\n"
        + ("\n".join(extra) + "\n\n" if extra else "")
        + f"{summary}"
        f"<!-- results:{task}:end -->"
    )
    replace_block(task, block)
    print(f"README.md: {task} results from {sweep}")


def replace_block(name: str, block: str, readme: Path | None = None) -> None:
    """Put `block` (which starts and ends with the markers) between README's markers for `name`."""
    readme = readme or ROOT / "README.md"
    text = readme.read_text()
    start, end = f"<!-- results:{name}:start -->", f"<!-- results:{name}:end -->"
    if start not in text or end not in text:
        sys.exit(f"error: README.md has no {start} ... {end} block")
    head, rest = text.split(start, 1)
    _, tail = rest.split(end, 1)
    readme.write_text(head + block + tail)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: readme_results.py TASK SWEEP_DIR")
    main(*sys.argv[1:])
