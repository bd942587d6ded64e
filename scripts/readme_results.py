"""Copy a paper experiment's summary.md into the README (never typed by hand).

    python scripts/readme_results.py text logs/paper_text
replaces the block between <!-- results:text:start --> and <!-- results:text:end -->.
"""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main(task: str, sweep_dir: str) -> None:
    sweep = Path(sweep_dir)
    if not (sweep / "summary.md").is_file():
        sys.exit(f"error: {sweep}/summary.md not found (run the multirun first)")
    summary = (sweep / "summary.md").read_text()
    block = (
        f"<!-- results:{task}:start -->\n"
        f"Produced by `python train.py -m experiment=paper_{task} hydra.sweep.dir=logs/{sweep.name}` "
        f"(copied from its summary.md by `scripts/readme_results.py`; lenient accuracy, mean ± std "
        f"over 10 repeats of stratified 10-fold CV; the sweep took 4 min wall on 2 cores).\n\n{summary}"
        f"<!-- results:{task}:end -->"
    )
    readme = ROOT / "README.md"
    text = readme.read_text()
    start, end = f"<!-- results:{task}:start -->", f"<!-- results:{task}:end -->"
    if start not in text or end not in text:
        sys.exit(f"error: README.md has no {start} ... {end} block")
    head, rest = text.split(start, 1)
    _, tail = rest.split(end, 1)
    readme.write_text(head + block + tail)
    print(f"README.md: {task} results from {sweep}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: readme_results.py TASK SWEEP_DIR")
    main(*sys.argv[1:])
