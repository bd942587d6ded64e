"""Accuracy of the --object word sense on a labelled list of household objects (name, synset
a person means; none of them among the text dataset's 100 objects), with every miss:

    python scripts/object_senses.py [data/object_senses/household.csv]
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from graspkit.object_lookup import lookup_object  # noqa: E402


def main(path: str) -> None:
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    misses = []
    for r in rows:
        found = lookup_object(r["name"])
        if found.synset != r["synset"]:
            misses.append((r["name"], r["synset"], found.synset))
    print(f"{len(rows) - len(misses)} of {len(rows)} right: accuracy {1 - len(misses) / len(rows):.3f}")
    for name, want, got in misses:
        print(f"  {name}: chose {got}, meant {want}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "data" / "object_senses" / "household.csv"))
