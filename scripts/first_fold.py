"""One fold of a task's protocol, for a quick look at a setting (never a reported figure: the
experiment records compare full protocols).

    OMP_NUM_THREADS=2 python scripts/first_fold.py task=grasp2d model=grasp_unet model.module.lr=0.001

Composes conf/train.yaml with the overrides, runs the task's protocol cut to its first split
through the task runner (train.py's code path, without the export) and prints the headline
metric, in a temporary folder.
"""

import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from graspkit.errors import GraspkitError, run_cli  # noqa: E402


def main(overrides: list[str]) -> None:
    from hydra import compose, initialize_config_dir
    from hydra.utils import instantiate
    from omegaconf import open_dict

    import graspkit.config  # noqa: F401  (resolvers)
    from evaluation.protocols import FirstSplits
    from graspkit.model_factory import build_model
    from graspkit.training import check_pairing, instantiate_datamodule

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=[*overrides, "logger=none"])
    out = Path(tempfile.mkdtemp(prefix="first_fold-"))
    with open_dict(cfg):
        cfg.paths.output_dir = str(out)
    check_pairing(cfg)
    if not cfg.task.get("protocol"):
        raise GraspkitError(f"task '{cfg.task.name}' holds its own protocols; run train.py instead")
    dm = instantiate_datamodule(cfg)
    dm.setup()
    runner = instantiate(cfg.task.runner)
    started = time.perf_counter()
    result = runner.cross_validate(build_model(cfg, dm), dm, FirstSplits(instantiate(cfg.task.protocol)))
    metrics = runner.evaluate(result, dm, out, cfg.model.name)
    name = cfg.optimized_metric
    print(f"{' '.join(overrides)}: {name} {metrics[name]:.3f} on the first split ({time.perf_counter() - started:.0f} s; {out})")


if __name__ == "__main__":
    run_cli(lambda: main(sys.argv[1:]))
