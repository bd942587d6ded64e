"""Where the repository is: conf/, data/ and logs/ are found from here (a leaf module: it imports nothing of graspkit)."""

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
