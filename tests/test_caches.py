"""First-use caches under concurrency: two processes that ask at once get one build, and both
succeed with the whole file (perception/cache.py, used by the noun index and the capture cache)."""

import os
import subprocess
import sys
import textwrap

import pytest

from tests.helpers import ROOT

# A process that asks for a cache entry whose build takes a while (so the two overlap), and
# records each build it does; it prints what it read.
ASK = textwrap.dedent("""
    import os, sys, time
    from pathlib import Path
    from perception.cache import cached_file

    target, log = Path(sys.argv[1]), Path(sys.argv[2])

    def write(tmp):
        with open(log, "a") as f:
            f.write(f"{os.getpid()}\\n")
        with open(tmp, "w") as f:
            for i in range(5):
                f.write(f"part {i}\\n")
                f.flush()
                time.sleep(0.2)

    print(cached_file(target, write).read_text(), end="")
""")


def _start(code: str, *args, env=None):
    return subprocess.Popen([sys.executable, "-c", code, *map(str, args)], cwd=ROOT, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)


def test_two_processes_one_build(tmp_path):
    target, log = tmp_path / "cache" / "entry.txt", tmp_path / "builds.log"
    procs = [_start(ASK, target, log) for _ in range(2)]
    outs = [p.communicate(timeout=120) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [o[1][-800:] for o in outs]
    whole = "".join(f"part {i}\n" for i in range(5))
    assert [o[0] for o in outs] == [whole, whole]
    assert len(log.read_text().split()) == 1  # one build
    assert sorted(p.name for p in target.parent.iterdir()) == ["entry.txt", "entry.txt.lock"]  # no partial file left


def test_failed_build_leaves_no_entry(tmp_path):
    from perception.cache import cached_file

    def write(tmp):
        tmp.write_text("half")
        raise RuntimeError("build failed")

    with pytest.raises(RuntimeError):
        cached_file(tmp_path / "entry.npz", write)
    assert not (tmp_path / "entry.npz").exists() and not list(tmp_path.glob("*partial*"))
    assert cached_file(tmp_path / "entry.npz", lambda tmp: tmp.write_text("ok")).read_text() == "ok"


def test_non_blocking_ask_while_another_builds(tmp_path):
    """blocking=False returns None at once while another process holds the build lock (the
    capture cache then builds other entries first and comes back)."""
    from perception.cache import cache_lock, cached_file

    target = tmp_path / "entry.txt"
    holder = _start("import sys, time\nfrom perception.cache import cache_lock\n"
                    "with cache_lock(__import__('pathlib').Path(sys.argv[1])):\n    print('held', flush=True)\n    time.sleep(3)\n",
                    target)
    assert holder.stdout.readline().strip() == "held"
    assert cached_file(target, lambda tmp: tmp.write_text("x"), blocking=False) is None
    holder.communicate(timeout=60)
    with cache_lock(target):
        pass
    assert cached_file(target, lambda tmp: tmp.write_text("x"), blocking=False).read_text() == "x"


@pytest.mark.slow
def test_noun_index_built_once_by_two_processes(tmp_path):
    """Two processes that both find the noun index missing: one builds it, the other waits,
    and both look words up (the collision that failed six text tests)."""
    code = ("import sys; from datamodules import wordnet as w; "
            "print(w.morphy_noun('knives'), w.noun_synsets('mug')[0]['name'])")
    env = {**os.environ, "GRASPKIT_NLTK_DATA": str(tmp_path / "nltk_data")}
    procs = [_start(code, env=env) for _ in range(2)]
    outs = [p.communicate(timeout=600) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [o[1][-800:] for o in outs]
    assert [o[0].split() for o in outs] == [["knife", "mug.n.01"]] * 2
    assert sum("building the WordNet noun index" in o[1] for o in outs) == 1  # one build
    corpus = tmp_path / "nltk_data" / "corpora" / "wordnet"
    assert not list(corpus.glob("*partial*"))
