"""The one exception type for bad user input (a file, a config value, a text).

It lives in the bottom layer so every layer can raise it without importing the CLIs' code;
`graspkit.errors.run_cli` turns it into one `error: ...` line and exit code 2.
"""


class GraspkitError(Exception):
    """An error caused by the user's input (file, config, text), reported as one line."""
