"""Arrows point inward (perception <- datamodules/models <- graspkit <- tasks <- CLIs, no
cycles), and the predict path loads no training stack."""

import subprocess
import sys

from tests.helpers import ROOT


def test_import_graph_has_no_cycles_or_outward_arrows():
    proc = subprocess.run([sys.executable, "scripts/import_graph.py", "."], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "cycles: none" in proc.stdout and "module cycles: none" in proc.stdout and "outward arrows: none" in proc.stdout


def test_predict_path_imports_no_training_stack():
    code = ("import sys, importlib, predict, graspkit\n"
            "from graspkit import registry\n"
            "for spec in registry.tasks().values():\n"
            "    importlib.import_module(spec.predictor)\n"
            "heavy = [m for m in ('lightning', 'pytorch_lightning', 'hydra', 'omegaconf', 'torch', 'graspkit.training',\n"
            "                     'graspkit.model_factory', 'tensorboard') if m in sys.modules]\n"
            "print(','.join(heavy))\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "", f"the predict path imported: {proc.stdout.strip()}"


def test_the_check_sees_string_imports_and_the_unpackaged_folders(tmp_path):
    """An outward arrow by a constant string (importlib) or into benchmarks/ or scripts/ fails the check."""
    for rel, body in {"perception/a.py": "import importlib\nimportlib.import_module('graspkit.tasks.sim.app')\n",
                      "graspkit/b.py": "from benchmarks.common import matmul_gflops\n",
                      "graspkit/cli.py": "import graspkit.tasks.sim.app\n",  # the graspkit command is a CLI: fine
                      "graspkit/tasks/c.py": "import perception.a\n"}.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(body)
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "import_graph.py"), str(tmp_path)],
                          capture_output=True, text=True)
    assert proc.returncode == 1
    bad = proc.stdout.split("outward arrows:")[1]
    assert "perception -> graspkit.tasks" in bad and "graspkit -> cli" in bad and "cli ->" not in bad


def test_the_check_fails_on_a_cycle_inside_a_package(tmp_path):
    """Two modules of one package importing each other (one of them inside a function) is a cycle."""
    for rel, body in {"sim/__init__.py": "", "sim/a.py": "from sim.b import f\n",
                      "sim/b.py": "def f():\n    from sim import a\n    return a\n",
                      "sim/c.py": "from . import b\n"}.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(body)
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "import_graph.py"), str(tmp_path)],
                          capture_output=True, text=True)
    assert proc.returncode == 1
    line = [ln for ln in proc.stdout.splitlines() if ln.startswith("module cycles:")][0]
    assert "sim.a <-> sim.b" in line and "sim.c" not in line
