"""Predict with an exported model, as `graspkit predict` does (the logic: graspkit/predict.py).

    python predict.py EXPORT_DIR --text "a small hand tool with a blade" [--json]
    python predict.py EXPORT_DIR --image scene.jpg [--out DIR] [--json]
    python predict.py --help     # every input kind, batch inputs and options
"""

from graspkit.errors import run_cli
from graspkit.predict import main

if __name__ == "__main__":
    run_cli(main)
