"""What the Panda hand can lift of each tool, from a tool-protocol job's records (the oracle's: the
right part known, so what fails is the hand): per tool its mass and length, the share of attempts
lifted, how the others ended, and for each executed grasp the lever arm (the horizontal distance from
the grasp to the tool's centre of mass, the settled pose re-made from the round's seed) and the torque
the tool's weight puts about the grasp, m g d; the opening the fingers stopped at.

    python scripts/tool_hand_limits.py logs/sim_tools/0_tool_oracle_0 [--out docs/results/tool_hand_limits.md]
"""

from __future__ import annotations

import argparse
import collections
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

G = 9.81


def settled_com(cfg, asset, seed: int) -> np.ndarray:
    from sim.worlds import world_kind

    world, _ = world_kind(cfg).make(cfg)
    try:
        world.generate("tool", {asset.name: asset}, 1, int(seed))
        uid = next(iter(world.bodies))
        return np.asarray(world.p.getBasePositionAndOrientation(uid)[0], float)
    finally:
        world.close()


def limits_table(job: Path) -> str:
    from perception.errors import GraspkitError
    from sim.tool_views import protocol_sim_config
    from sim.tools import load_tools
    from sim.worlds import CACHE

    path = job / "attempts.jsonl"
    if not path.is_file():
        raise GraspkitError(f"{path} not found (a tool-protocol job: python simulate.py -m experiment=sim_tools)")
    rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    if not rows or rows[0].get("scene") != "tool":
        raise GraspkitError(f"{job}: not a tool-protocol job (scene tool)")
    cfg = protocol_sim_config("tools")
    tools = load_tools(ROOT / "data" / "workshop_tools", CACHE)
    per = collections.defaultdict(list)
    for r in rows:
        per[r["objects_placed"][0]].append(r)
    lines = ["| tool | mass kg | length cm | lifted % | lever arm cm (median) | torque N m (median) | "
             "opening cm (median, lifted) | the others ended |", "|---|---|---|---|---|---|---|---|"]
    for name in sorted(per):
        asset, rs = tools[name], per[name]
        executed = [r for r in rs if r.get("executed")]
        arms, torques = [], []
        for r in executed:
            com = settled_com(cfg, asset, r["round_seed"])
            d = float(np.linalg.norm(np.asarray(r["grasp"]["position_m"][:2]) - com[:2]))
            arms.append(100 * d)
            torques.append(asset.mass * G * d)
        lifted = [r for r in rs if r.get("lifted")]
        ends = collections.Counter(r["outcome"] for r in rs if not r.get("lifted"))
        openings = [100 * r["opening_m"] for r in lifted if r.get("opening_m") is not None]
        med = lambda v: f"{np.median(v):.1f}" if v else "–"  # noqa: E731
        lines.append(f"| {name} | {asset.mass:.3f} | {100 * np.ptp(asset.vertices, 0).max():.0f} | "
                     f"{100 * len(lifted) / len(rs):.0f} | {med(arms)} | {np.median(torques) if torques else 0:.2f} | "
                     f"{med(openings)} | " + ", ".join(f"{k} {v}" for k, v in ends.most_common()) + " |")
    return (f"From `{job}` ({rows[0]['planner']}, {len(rows)} attempts): `python scripts/tool_hand_limits.py {job}`.\n\n"
            + "\n".join(lines) + "\n")


def main(argv=None) -> int:
    from perception.errors import GraspkitError

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("job", type=Path, help="a tool-protocol job folder (attempts.jsonl)")
    ap.add_argument("--out", type=Path, help="also write the table here")
    args = ap.parse_args(argv)
    try:
        text = limits_table(args.job)
    except GraspkitError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
