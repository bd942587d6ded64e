"""The lock matches pyproject.toml: every requirement (and the test extra) is pinned in
requirements.lock at a version its range admits, with hashes (checked offline; `make lock-check`
re-resolves against the registry)."""

import re
import tomllib

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

from tests.helpers import ROOT


def _pins():
    text = (ROOT / "requirements.lock").read_text()
    pins = {canonicalize_name(m[1]): m[2] for m in re.finditer(r"^([A-Za-z0-9_.\-]+)==([^\s\\]+)", text, re.M)}
    blocks = re.split(r"\n(?=[A-Za-z0-9])", text)
    unhashed = [b.split("==")[0] for b in blocks if "==" in b.split("\n")[0] and "--hash=sha256:" not in b]
    return pins, unhashed


def test_every_requirement_is_pinned_in_range_with_hashes():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    requirements = [Requirement(r) for r in project["dependencies"] + project["optional-dependencies"]["test"]]
    pins, unhashed = _pins()
    assert not unhashed, f"pins without hashes: {unhashed}"
    missing = [str(r) for r in requirements if canonicalize_name(r.name) not in pins]
    assert not missing, f"in pyproject.toml but not in requirements.lock (run `make lock`): {missing}"
    outside = [f"{r} (locked {pins[canonicalize_name(r.name)]})" for r in requirements
               if not r.specifier.contains(pins[canonicalize_name(r.name)], prereleases=True)]
    assert not outside, f"locked outside pyproject.toml's range (run `make lock`): {outside}"
    # the build backend and the installer come from the lock too
    assert "setuptools" in pins and "uv" in pins
