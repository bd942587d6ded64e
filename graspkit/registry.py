"""The task registry: what tasks exist, and for each its runner, predictor, predict inputs,
trusted export types, configs and README section.

A task is a package `graspkit/tasks/<name>/` whose `__init__.py` declares `SPEC = TaskSpec(...)`
(importing nothing heavy), with `runner.py` (protocol, metrics, export: the training side) and
`predictor.py` (inference from an export alone), plus its configs `conf/task/<name>.yaml`,
`conf/data/*.yaml` and `conf/model/*.yaml` (each naming `task: <name>`) and
`conf/experiment/paper_<name>.yaml`, `benchmarks/<name>_benchmark.py` and `notebooks/<name>.ipynb`. predict.py, export loading, the README generator, the
benchmarks, the notebooks and `train.py --help` read this registry; adding a task touches
nothing else. The contracts the modules fulfil are `graspkit.contracts`.
"""

from __future__ import annotations

import functools
import importlib
import pkgutil
from dataclasses import dataclass
from pathlib import Path

from graspkit.root import REPO_ROOT
from perception.errors import GraspkitError

CONF = REPO_ROOT / "conf"

# predict.py's input flags: the flag -> its help. A task lists the ones it accepts.
INPUT_KINDS = {
    "text": "a description of the object",
    "object": "an object name, described from WordNet (offline)",
    "image": "an RGB image file (scene: or an RGB-D capture .npz with rgb, depth, K)",
    "mesh": "a mesh to capture (rendered views) and classify",
    "rgbd": "a real single-view RGB-D capture .npz (rgb, depth, K)",
    "points": "an object point cloud (.ply/.pcd/.xyz), z up",
    "depth": "a depth view: .npz (depth metres, K, T_world_camera) or .npy/.png with --camera",
}


@dataclass(frozen=True)
class TaskSpec:
    name: str  # the one name: task=<name>, conf/task/<name>.yaml, export model.json "task"
    title: str  # one line for help and reports
    paper: str  # the paper it reproduces
    inputs: tuple[str, ...]  # predict.py input kinds (keys of INPUT_KINDS)
    protocol: str  # how the paper table's figures are computed, one line
    trusted_types: tuple[str, ...] = ()  # types beyond scikit-learn/NumPy its skops exports may hold
    legacy_names: tuple[str, ...] = ()  # names in model.json of exports written before a rename
    options: tuple[str, ...] = ()  # predict.py options beyond the input it takes (depth; keys of OPTIONS)
    # the smallest real run of the task (overrides): the contract test fits every model config
    # of the task with these, plus trainer.max_epochs=1
    smoke: tuple[str, ...] = ()
    # a real input of its first predict kind: the text itself, or a path relative to the repository
    example: str = ""

    def example_input(self) -> tuple[str, str]:
        """(predict input kind, value) of `example`: a file path resolved in the repository."""
        kind = self.inputs[0]
        return kind, self.example if kind in ("text", "object") else str(REPO_ROOT / self.example)

    @property
    def runner(self) -> str:
        return f"graspkit.tasks.{self.name}.runner"

    @property
    def predictor(self) -> str:
        return f"graspkit.tasks.{self.name}.predictor"

    @property
    def experiment(self) -> str:
        return f"paper_{self.name}"

    @property
    def benchmark(self) -> Path:
        return REPO_ROOT / "benchmarks" / f"{self.name}_benchmark.py"

    @property
    def notebook(self) -> Path:
        return REPO_ROOT / "notebooks" / f"{self.name}.ipynb"

    def load_predictor(self, export_dir):
        """The task's predictor on an export folder (`predictor.Predictor(export_dir)`)."""
        return importlib.import_module(self.predictor).Predictor(export_dir)

    def models(self) -> dict[str, str]:
        return _configs("model", self.name)

    def data(self) -> dict[str, str]:
        return _configs("data", self.name)


@functools.lru_cache(maxsize=1)
def tasks() -> dict[str, TaskSpec]:
    """Every task package under graspkit/tasks, by name (in their folder order)."""
    # found by folder, imported by name: the tasks depend on the registry, not the reverse
    found = {}
    for info in sorted(pkgutil.iter_modules([str(Path(__file__).parent / "tasks")]), key=lambda i: i.name):
        if not info.ispkg:
            continue
        spec = getattr(importlib.import_module(f"graspkit.tasks.{info.name}"), "SPEC", None)
        if isinstance(spec, TaskSpec):
            found[spec.name] = spec
    return dict(sorted(found.items(), key=lambda kv: ORDER.index(kv[0]) if kv[0] in ORDER else len(ORDER)))


ORDER = ("text", "purpose", "scene", "shape3d", "grasp2d", "grasp6d")  # the README's order; other tasks follow


def get(name: str) -> TaskSpec:
    """The task called `name` (or a legacy name of it); unknown names are a one-line error."""
    for spec in tasks().values():
        if name == spec.name or name in spec.legacy_names:
            return spec
    raise GraspkitError(f"unknown task '{name}' (known: {', '.join(tasks())})")


def trusted_types(name: str) -> list[str]:
    return list(get(name).trusted_types)


def _first_comment(path: Path) -> str:
    for line in path.read_text().splitlines():
        if line.startswith("#") and not line.startswith("# @package"):
            return line.lstrip("# ").strip()
    return ""


def _configs(group: str, task: str) -> dict[str, str]:
    """conf/<group>/*.yaml entries that belong to `task` -> their description (the `description`
    key, else the first comment line). Per-task default aliases (`defaults:` only) are skipped."""
    import yaml

    out = {}
    for path in sorted((CONF / group).glob("*.yaml")):
        body = yaml.safe_load(path.read_text()) or {}
        if body.get("task") == task:
            out[path.stem] = body.get("description") or _first_comment(path)
    return out


def experiments() -> dict[str, str]:
    return {p.stem: _first_comment(p) for p in sorted((CONF / "experiment").glob("*.yaml"))}


def help_text() -> str:
    """`python train.py --help`: the tasks, each with its models and data, and the experiments."""
    lines = ["graspkit: python train.py [task=NAME] [model=NAME] [data=NAME] [experiment=NAME] [key=value ...]",
             "         python train.py -m experiment=paper_NAME     (a paper's table: summary.md in the sweep dir)", ""]
    for spec in tasks().values():
        lines.append(f"task={spec.name}: {spec.title}")
        for group, entries in (("model", spec.models()), ("data", spec.data())):
            for name, desc in entries.items():
                lines.append(f"    {group}={name:<18} {desc}")
        lines.append("")
    lines.append("experiments (python train.py -m experiment=NAME):")
    for name, desc in experiments().items():
        lines.append(f"    {name:<20} {desc}")
    lines += ["", "Other groups: trainer (default, gpu, ddp), callbacks, logger, hparams_search (*_optuna),",
              "hydra/launcher (local_parallel, slurm). Show the composed config: python train.py --cfg job"]
    return "\n".join(lines)
