"""The `graspkit` command (also `python -m graspkit`):

    graspkit serve EXPORT [--host 127.0.0.1] [--port 8000] [--max-mb 20]
    graspkit predict EXPORT ...      (graspkit predict --help)
    graspkit sim [KEY=VALUE ...]     (the physics benchmark: simulate.py's Hydra app, graspkit sim --help;
                                      grasp labels from physics: graspkit sim mode=labels ...)
"""

from __future__ import annotations

import argparse
import sys

from graspkit.errors import GraspkitError, OneLineArgumentParser, run_cli


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["predict"]:
        from graspkit.predict import main as predict

        return predict(argv[1:], prog="graspkit predict")
    if argv[:1] == ["sim"]:  # simulate.py's Hydra app, which reads its overrides from sys.argv
        from graspkit.tasks.sim.app import main as simulate

        saved, sys.argv = sys.argv, ["graspkit sim", *argv[1:]]
        try:
            return simulate()
        finally:
            sys.argv = saved
    p = OneLineArgumentParser(prog="graspkit", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("serve", help="serve an export over HTTP (LitServe)")
    s.add_argument("export_dir", help="an export folder written by train.py (…/export)")
    s.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1: this machine only)")
    s.add_argument("--port", type=int, default=8000)
    s.add_argument("--max-mb", type=float, default=20.0, help="largest request body in MiB (larger: 413)")
    s.add_argument("--timeout", type=float, default=30.0, help="seconds a request may wait for the model")
    sub.add_parser("predict", help="predict with an export (graspkit predict --help)")
    sub.add_parser("sim", help="the physics benchmark and its grasp labels: simulate.py's options (graspkit sim --help)")
    args = p.parse_args(argv)
    if args.command == "serve":
        if not 0 < args.port < 65536:
            raise GraspkitError(f"port must be 1-65535, not {args.port}")
        from graspkit.serve import serve

        return serve(args.export_dir, args.host, args.port, args.max_mb, args.timeout)
    return None


def entry() -> None:
    """The console script: errors as one line and exit code 2, as every graspkit CLI."""
    run_cli(main)


if __name__ == "__main__":
    entry()
