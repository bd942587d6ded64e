"""Every task's benchmark (benchmarks/<task>_benchmark.py, from graspkit.registry), one after
the other; figures are printed, never asserted.   python benchmarks/run_all.py [TASK ...]"""

from __future__ import annotations

import subprocess
import sys

from graspkit import registry


def main(names: list[str]) -> int:
    specs = [registry.get(n) for n in names] if names else list(registry.tasks().values())
    failed = []
    for spec in specs:
        print(f"== {spec.name}: {spec.benchmark.name}", flush=True)
        if subprocess.run([sys.executable, str(spec.benchmark)]).returncode != 0:
            failed.append(spec.name)
    if failed:
        print(f"benchmarks failed: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
