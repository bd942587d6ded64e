"""python -m graspkit serve EXPORT ... (see graspkit.cli)."""

from graspkit.cli import main
from graspkit.errors import run_cli

run_cli(main)
