"""Offline WordNet 3.0 for NLTK, built from the Debian packages (no download at run time).

NLTK's reader wants real files in `<dir>/corpora/wordnet/` (it refuses symlinks that leave
the folder) plus a `lexnames` file that Debian does not ship, so we copy the dictionary
files and write `lexnames` from the lexnames(5WN) table.
"""

from __future__ import annotations

import functools
import os
import shutil
import warnings
from pathlib import Path

from perception.errors import GraspkitError

DEBIAN_WORDNET = Path("/usr/share/wordnet")
REPO_ROOT = Path(__file__).resolve().parent.parent
NLTK_DATA = Path(os.environ.get("GRASPKIT_NLTK_DATA", REPO_ROOT / ".cache" / "nltk_data"))
WORDNET_FILES = [
    f"{kind}.{pos}" for kind in ("data", "index") for pos in ("noun", "verb", "adj", "adv")
] + [f"{pos}.exc" for pos in ("noun", "verb", "adj", "adv")] + ["index.sense", "cntlist.rev"]  # cntlist.rev: SemCor sense counts

# lexnames(5WN): file number, lexicographer file name, syntactic category (1 n, 2 v, 3 adj, 4 adv).
LEXNAMES = (
    "adj.all 3|adj.pert 3|adv.all 4|noun.Tops 1|noun.act 1|noun.animal 1|noun.artifact 1|"
    "noun.attribute 1|noun.body 1|noun.cognition 1|noun.communication 1|noun.event 1|"
    "noun.feeling 1|noun.food 1|noun.group 1|noun.location 1|noun.motive 1|noun.object 1|"
    "noun.person 1|noun.phenomenon 1|noun.plant 1|noun.possession 1|noun.process 1|"
    "noun.quantity 1|noun.relation 1|noun.shape 1|noun.state 1|noun.substance 1|noun.time 1|"
    "verb.body 2|verb.change 2|verb.cognition 2|verb.communication 2|verb.competition 2|"
    "verb.consumption 2|verb.contact 2|verb.creation 2|verb.emotion 2|verb.motion 2|"
    "verb.perception 2|verb.possession 2|verb.social 2|verb.stative 2|verb.weather 2|adj.ppl 3"
).split("|")


def wordnet_dir(root: Path = NLTK_DATA) -> Path:
    return Path(root) / "corpora" / "wordnet"


def prepare_wordnet(root: Path = NLTK_DATA, source: Path = DEBIAN_WORDNET) -> Path:
    """Copy the Debian WordNet files into an NLTK data dir; idempotent. Returns the corpus dir."""
    target = wordnet_dir(root)
    if (target / "lexnames").is_file() and all((target / f).is_file() for f in WORDNET_FILES):
        return target
    missing = [f for f in WORDNET_FILES if not (Path(source) / f).is_file()]
    if missing:
        raise GraspkitError(
            f"WordNet files missing in {source} ({', '.join(missing[:3])}...): "
            "install the Debian packages wordnet-base and wordnet-sense-index (`make setup`)"
        )
    target.mkdir(parents=True, exist_ok=True)
    for name in WORDNET_FILES:
        shutil.copyfile(Path(source) / name, target / name)
    lines = [f"{i:02d}\t{entry.split()[0]}\t{entry.split()[1]}" for i, entry in enumerate(LEXNAMES)]
    (target / "lexnames").write_text("\n".join(lines) + "\n")
    return target


@functools.lru_cache(maxsize=1)
def load_wordnet():
    """The NLTK WordNet reader on the project's copy (loaded once per process: ~10 s)."""
    import nltk
    from nltk.corpus.reader.wordnet import WordNetCorpusReader

    corpus = prepare_wordnet()
    # NLTK only opens files under a root on nltk.data.path (its path sandbox).
    if str(NLTK_DATA) not in nltk.data.path:
        nltk.data.path.append(str(NLTK_DATA))
    with warnings.catch_warnings():  # "multilingual functions are not available": we use English only
        warnings.simplefilter("ignore", UserWarning)
        return WordNetCorpusReader(str(corpus), None)


if __name__ == "__main__":
    print(prepare_wordnet())
