"""Re-create a run's deployable export (ONNX / skops + model.json) from the run folder.

    python export.py RUN_DIR [--out DIR]

RUN_DIR is a train.py run folder (it holds .hydra/config.yaml; Lightning runs also
checkpoints/last.ckpt, loaded with weights_only=True). The default output is RUN_DIR/export;
predict.py runs the result. Use it after resuming or copying a run, or to export into a
deployment folder.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import graspkit.config  # noqa: F401  (registers the config resolvers)
from graspkit.errors import GraspkitError, OneLineArgumentParser, run_cli


def main(argv=None) -> Path:
    p = OneLineArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir", help="a train.py run folder (…/runs/<time>_<model>)")
    p.add_argument("--out", help="where to write the export (default: RUN_DIR/export)")
    args = p.parse_args(argv)

    from omegaconf import OmegaConf, open_dict
    from omegaconf.errors import OmegaConfBaseException

    run = Path(args.run_dir)
    cfg_file = run / ".hydra" / "config.yaml"
    if not cfg_file.is_file():
        raise GraspkitError(f"{run} is not a train.py run folder (no .hydra/config.yaml)")
    try:
        cfg = OmegaConf.load(cfg_file)
    except (OmegaConfBaseException, ValueError, OSError) as exc:
        raise GraspkitError(f"{cfg_file}: unreadable config ({exc})") from None
    for key in ("task", "model", "data", "trainer", "paths"):
        if key not in cfg:
            raise GraspkitError(f"{cfg_file}: not a train.py config (no '{key}')")
    with open_dict(cfg):
        cfg.paths.output_dir = str(run.resolve())  # the run's own folder: checkpoints/ lives there
        cfg.resume = True  # the final fit restores checkpoints/last.ckpt instead of training
        cfg.logger = {}  # re-exporting adds no new log versions to the run

    from graspkit.training import export_run

    out = export_run(cfg, Path(args.out) if args.out else run / "export")
    print(f"export written: {out}")
    return out


if __name__ == "__main__":
    run_cli(main)
