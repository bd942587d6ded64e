"""Every task's benchmark (benchmarks/<task>_benchmark.py, from graspkit.registry) and the physics
benchmark's (sim), one after the other; figures are printed, never asserted.
    python benchmarks/run_all.py [TASK|sim ...]"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from graspkit import registry

OTHERS = {"sim": Path(__file__).parent / "sim_benchmark.py"}  # benchmarks of what is not a task


def main(names: list[str]) -> int:
    if names:
        scripts = {n: OTHERS[n] if n in OTHERS else registry.get(n).benchmark for n in names}
    else:
        scripts = {**{s.name: s.benchmark for s in registry.tasks().values()}, **OTHERS}
    failed = []
    for name, script in scripts.items():
        print(f"== {name}: {script.name}", flush=True)
        if subprocess.run([sys.executable, str(script)]).returncode != 0:
            failed.append(name)
    if failed:
        print(f"benchmarks failed: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
