"""What the task notebooks share: find a paper sweep or run a small one, show its tables.

A notebook shows the full paper experiment when its sweep folder exists (made by the README's
command); otherwise, or with GRASPKIT_NOTEBOOK_QUICK=1 (CI), it runs the same experiment with
a smaller protocol into logs/notebooks/<name>, so every notebook runs on a fresh clone.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from graspkit.root import REPO_ROOT


def _full_or_quick(full: str, marker: str, name: str, command: list[str], out_key: str) -> Path:
    """`full` (relative to the repo) if it holds `marker` and quick mode is off, else a fresh
    small run of `python <command...> <out_key>=logs/notebooks/<name>`."""
    full_dir = REPO_ROOT / full
    if os.environ.get("GRASPKIT_NOTEBOOK_QUICK") != "1" and (full_dir / marker).is_file():
        print(f"showing the full experiment: {full_dir}")
        return full_dir
    out = REPO_ROOT / "logs" / "notebooks" / name
    cmd = [sys.executable, *command, f"{out_key}={out}"]
    print("running a small version of the experiment:\n  python " + " ".join(cmd[1:]))
    proc = subprocess.run(cmd, cwd=REPO_ROOT, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"the experiment failed:\n{proc.stderr[-3000:]}")
    return out


def paper_sweep(name: str, full: str, quick: list[str]) -> Path:
    """A paper sweep's folder: `full` if it holds summary.json, else `train.py -m <quick...>`."""
    return _full_or_quick(full, "summary.json", name, ["train.py", "-m", *quick], "hydra.sweep.dir")


def sim_sweep(full: str, quick: list[str]) -> Path:
    """The physics benchmark's sweep: `full` if it holds sim_table.md, else `simulate.py -m <quick...>`."""
    return _full_or_quick(full, "sim_table.md", "sim", ["simulate.py", "-m", *quick], "hydra.sweep.dir")


def paper_run(name: str, full: str, quick: list[str]) -> Path:
    """A single run's folder: `full` if it holds metrics.json, else `train.py <quick...>`."""
    return _full_or_quick(full, "metrics.json", name, ["train.py", *quick], "hydra.run.dir")


def predict(*args) -> subprocess.CompletedProcess:
    """`predict.py ARGS` as a user runs it, in this kernel (graspkit.predict.main: the same
    code without a new process, so a notebook does not import torch once per call); a
    CompletedProcess with what the command prints as its stdout."""
    from graspkit.errors import GraspkitError
    from graspkit.predict import main

    argv, lines = [str(a) for a in args], []
    try:
        main(argv, prog="predict.py", emit=lines.append)
    except (GraspkitError, SystemExit) as exc:
        raise RuntimeError(f"predict.py {' '.join(argv)}: {exc}") from None
    return subprocess.CompletedProcess(["predict.py", *argv], 0, "".join(line + "\n" for line in lines), "")


def job_dirs(sweep: Path, file: str) -> list[Path]:
    """The sweep's job folders that hold `file`, in job order."""
    from graspkit.hydra_callbacks import job_number

    return sorted((p for p in Path(sweep).iterdir() if (p / file).exists()), key=job_number)
