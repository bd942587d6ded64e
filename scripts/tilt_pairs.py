"""Tilted against top-down approaches on the same candidates: two grasp-label folders made with the
same seeds and settings except labels.tilt_deg (sim/labels.py draws the tilts from their own
stream, so candidate i of a scene is the same grasp in both). Prints the paired success rates.

    python scripts/tilt_pairs.py logs/sim_labels logs/sim_labels_tilt30
"""

import json
import sys
from pathlib import Path


def records(folder: Path, shards: set[str]) -> list[dict]:
    return [r for r in map(json.loads, (folder / "grasps.jsonl").read_text().splitlines()) if r["shard"] in shards]


def main(flat: str, tilted: str) -> None:
    shards = set(json.loads((Path(tilted) / "manifest.json").read_text())["shards"])
    a, b = records(Path(flat), shards), records(Path(tilted), shards)
    key = lambda r: (r["shard"], r["seed"], r["u"], r["v"], r["angle"])  # noqa: E731
    index = {key(r): r for r in a}
    pairs = [(index[key(r)], r) for r in b if r["tilt_deg"] > 0 and key(r) in index]
    if not pairs:
        sys.exit("no tilted candidates with a top-down twin (same seeds and settings?)")
    top = sum(p[0]["success"] for p in pairs) / len(pairs)
    tilt = sum(p[1]["success"] for p in pairs) / len(pairs)
    causes = {}
    for _, r in pairs:
        causes[r["cause"]] = causes.get(r["cause"], 0) + 1
    print(f"{len(pairs)} tilted candidates in {len(shards)} shards (tilt {min(r['tilt_deg'] for _, r in pairs):.1f}-"
          f"{max(r['tilt_deg'] for _, r in pairs):.1f} deg): lifted top-down {top:.3f}, tilted {tilt:.3f}")
    print(f"tilted outcomes by cause: {dict(sorted(causes.items()))}")
    print(f"either lifts: {sum(p[0]['success'] or p[1]['success'] for p in pairs) / len(pairs):.3f}")
    flat = [(index[key(r)], r) for r in b if r["tilt_deg"] == 0 and key(r) in index]
    print(f"untilted candidates with the same outcome in both folders: {sum(p[0]['success'] == p[1]['success'] for p in flat)} "
          f"of {len(flat)}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
