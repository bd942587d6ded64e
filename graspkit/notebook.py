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

from graspkit import REPO_ROOT


def paper_sweep(name: str, full: str, quick: list[str]) -> Path:
    """The sweep folder to show: `full` (relative to the repo) if it holds a summary and quick
    mode is off, else a fresh quick run of `train.py -m <quick...>`."""
    full_dir = REPO_ROOT / full
    if os.environ.get("GRASPKIT_NOTEBOOK_QUICK") != "1" and (full_dir / "summary.json").is_file():
        print(f"showing the full paper experiment: {full_dir}")
        return full_dir
    out = REPO_ROOT / "logs" / "notebooks" / name
    cmd = [sys.executable, "train.py", "-m", *quick, f"hydra.sweep.dir={out}"]
    print("running a small version of the paper experiment:\n  python " + " ".join(cmd[1:]))
    proc = subprocess.run(cmd, cwd=REPO_ROOT, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"the experiment failed:\n{proc.stderr[-3000:]}")
    return out


def sim_sweep(full: str, quick: list[str]) -> Path:
    """The physics benchmark's sweep to show: `full` if it holds sim_table.md and quick mode is
    off, else a fresh small `simulate.py -m <quick...>` into logs/notebooks/sim."""
    full_dir = REPO_ROOT / full
    if os.environ.get("GRASPKIT_NOTEBOOK_QUICK") != "1" and (full_dir / "sim_table.md").is_file():
        print(f"showing the full benchmark: {full_dir}")
        return full_dir
    out = REPO_ROOT / "logs" / "notebooks" / "sim"
    cmd = [sys.executable, "simulate.py", "-m", *quick, f"hydra.sweep.dir={out}"]
    print("running a small version of the benchmark:\n  python " + " ".join(cmd[1:]))
    proc = subprocess.run(cmd, cwd=REPO_ROOT, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"the benchmark failed:\n{proc.stderr[-3000:]}")
    return out


def paper_run(name: str, full: str, quick: list[str]) -> Path:
    """The run folder to show: `full` if it holds metrics.json and quick mode is off, else a
    fresh quick single run of `train.py <quick...>` into logs/notebooks/<name>."""
    full_dir = REPO_ROOT / full
    if os.environ.get("GRASPKIT_NOTEBOOK_QUICK") != "1" and (full_dir / "metrics.json").is_file():
        print(f"showing the full experiment: {full_dir}")
        return full_dir
    out = REPO_ROOT / "logs" / "notebooks" / name
    cmd = [sys.executable, "train.py", *quick, f"hydra.run.dir={out}"]
    print("running a small version of the experiment:\n  python " + " ".join(cmd[1:]))
    proc = subprocess.run(cmd, cwd=REPO_ROOT, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"the experiment failed:\n{proc.stderr[-3000:]}")
    return out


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
