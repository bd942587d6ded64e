"""The antipodal sampler's settings on VGN's train sets (never the test sets): rounds of clutter
removal under a protocol, with AntipodalConfig fields overridden, GSR / DR and failure causes.

    python scripts/tune_antipodal.py --scene pile --view side --rounds 12 --set table_scale=false
    python scripts/tune_antipodal.py --scene single --set margin=0.01        (strict, YCB train meshes)
    python scripts/tune_antipodal.py --planner logs/paper_grasp6d/export --set threshold=0.8   (a grasp6d export)

Round r is scene 500000 + r (the benchmark's test rounds are seed * 100000 + r with seed < 5).
"""

from __future__ import annotations

import argparse
import time
import numpy as np
import yaml

from graspkit.root import REPO_ROOT
from graspkit.errors import GraspkitError, run_cli
from graspkit.tasks.sim.settings import protocol_config  # noqa: F401  (tests/test_sim_vgn.py reads it here)


def main(argv=None) -> None:
    from graspkit.errors import OneLineArgumentParser
    from graspkit.tasks.sim.object_sets import object_set
    from sim.antipodal import AntipodalPlanner
    from sim.protocol import Recorder, run_round, summarize

    p = OneLineArgumentParser(prog="tune_antipodal.py", description=__doc__.splitlines()[0])
    p.add_argument("--scene", default="packed", choices=("packed", "pile", "single"))
    p.add_argument("--view", default="side", choices=("side", "edge", "overhead"))
    p.add_argument("--protocol", default=None, help="default: vgn (single: strict)")
    p.add_argument("--rounds", type=int, default=12, help="rounds (single: poses per mesh)")
    p.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                   help="a setting: an AntipodalConfig field, or a grasp6d export's DecodeConfig field")
    p.add_argument("--planner", default="antipodal", help="antipodal, or an export folder (simulate.py's planner=)")
    args = p.parse_args(argv)
    protocol = args.protocol or ("strict" if args.scene == "single" else "vgn")
    cfg = protocol_config(protocol)
    from dataclasses import replace

    from graspkit.tasks.sim.planners import load_planner

    planner = AntipodalPlanner(view=args.view) if args.planner == "antipodal" else load_planner(args.planner)
    planner.view = args.view
    if hasattr(planner, "protocol"):  # a scorer export ranks by the head of the protocol its grasps are judged by
        planner.protocol = protocol
    settings = planner.cfg if args.planner == "antipodal" else getattr(getattr(planner, "predictor", None), "decode_cfg", None)
    fields = {}
    if args.planner != "antipodal" and hasattr(planner, "set_decode") and settings is None:  # a scorer export
        for item in args.set:
            key, sep, value = item.partition("=")
            if not sep:
                raise GraspkitError(f"--set takes a FIELD=VALUE of this planner's settings, not '{item}'")
            fields[key] = yaml.safe_load(value)
        planner.set_decode(fields)
        args.set = []
    for item in args.set:
        key, sep, value = item.partition("=")
        if settings is None or not sep or key not in type(settings).__dataclass_fields__:
            known = "none" if settings is None else ", ".join(type(settings).__dataclass_fields__)
            raise GraspkitError(f"--set takes a FIELD=VALUE of this planner's settings ({known}), not '{item}'")
        fields[key] = yaml.safe_load(value)
    if fields and args.planner == "antipodal":
        planner = AntipodalPlanner(replace(settings, **fields), view=args.view)
    elif fields and settings is not None:
        planner.predictor.decode_cfg = replace(settings, **fields)
    assets, _ = object_set(cfg, args.scene, "train", REPO_ROOT / "data" / "ycb_meshes")
    rec = Recorder(None)
    started = time.perf_counter()
    if args.scene == "single":
        for i, name in enumerate(sorted(assets)):
            for j in range(args.rounds):
                run_round({name: assets[name]}, planner, cfg, "single", 500000 + 1000 * i + j, 1, rec)
    else:
        for r in range(args.rounds):
            run_round(assets, planner, cfg, args.scene, 500000 + r, 5, rec)
    s = summarize(rec.rows)
    plan_ms = np.median([r["plan_ms"] for r in rec.rows if "plan_ms" in r])
    gsr = "no attempt" if s["gsr"] is None else f"{100 * s['gsr']:.1f}"
    print(f"{protocol} {args.scene} {args.view} {fields}: GSR {gsr} DR {100 * s['dr']:.1f} ({s['attempts']} grasps, "
          f"{s['objects']} objects) causes {s['causes']}; {time.perf_counter() - started:.0f} s, {plan_ms:.0f} ms per plan")


if __name__ == "__main__":
    run_cli(main)
