"""A planner's settings on the train objects (never the test sets): one benchmark job through
simulate.py's own job (graspkit.tasks.sim.benchmark), with simulate.py's Hydra overrides; it prints
GSR / DR and the failure causes and writes nothing.

    python scripts/tune_antipodal.py scene=pile view=side rounds=12 +decode.table_scale=false
    python scripts/tune_antipodal.py scene=single poses=3 +decode.margin=0.01          (strict, YCB train meshes)
    python scripts/tune_antipodal.py planner=logs/paper_grasp6d/export +decode.threshold=0.8   (a grasp6d export)
    python scripts/tune_antipodal.py protocol=edge scene=packed rounds=12

Defaults: planner=antipodal, protocol=vgn (scene=single: strict), meshes=train, seed=5: round r is
scene 500000 + r (the benchmark's test rounds are seed * 100000 + r with seed < 5).
"""

from __future__ import annotations

import sys

from graspkit.errors import GraspkitError, run_cli
from graspkit.tasks.sim.settings import protocol_config  # noqa: F401  (tests/test_sim_vgn.py reads it here)

TRAIN_SEED = 5  # round_seed(5, r) = 500000 + r: scenes no test job uses


def overrides(argv: list[str]) -> list[str]:
    """The job's Hydra overrides: the tuner's defaults, then the user's; test objects are refused."""
    keys = {a.split("=", 1)[0].lstrip("+~") for a in argv}
    if any(a.split("=", 1)[0] == "meshes" and a.split("=", 1)[1] != "train" for a in argv if "=" in a):
        raise GraspkitError("the tuner runs on the train objects only (meshes=train); test sets are for reported tables")
    if any(a.startswith("-") for a in argv):
        raise GraspkitError(f"the tuner takes simulate.py's overrides (key=value), not {[a for a in argv if a.startswith('-')]}")
    single = "scene=single" in argv
    out = ["meshes=train", f"seed={TRAIN_SEED}", "pictures=false", "planner=antipodal"]
    if "protocol" not in keys and "cell" not in keys:
        out.append("protocol=strict" if single else "protocol=vgn")
    return out + list(argv)


def main(argv=None) -> None:
    from graspkit.tasks.sim.benchmark import benchmark
    from graspkit.tasks.sim.jobs import one_line
    from graspkit.tasks.sim.settings import compose

    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] in (["-h"], ["--help"]):
        print(__doc__)
        return
    cfg = compose(overrides(argv))
    m = benchmark(cfg, out=None).metrics
    print(one_line(m) + f"; causes {m['causes']}; {m['seconds']:.0f} s")


if __name__ == "__main__":
    run_cli(main)
