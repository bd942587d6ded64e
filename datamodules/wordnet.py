"""Offline WordNet 3.0 for NLTK, built from the Debian packages (no download at run time).

NLTK's reader wants real files in `<dir>/corpora/wordnet/` (it refuses symlinks that leave
the folder) plus a `lexnames` file that Debian does not ship, so we copy the dictionary
files and write `lexnames` from the lexnames(5WN) table.
"""

from __future__ import annotations

import functools
import json
import os
import shutil
import sys
import warnings
from pathlib import Path

from perception.cache import atomic_path, cache_lock, cached_file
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

    def complete() -> bool:
        return (target / "lexnames").is_file() and all((target / f).is_file() for f in WORDNET_FILES)

    if complete():
        return target
    missing = [f for f in WORDNET_FILES if not (Path(source) / f).is_file()]
    if missing:
        raise GraspkitError(
            f"WordNet files missing in {source} ({', '.join(missing[:3])}...): "
            "install the Debian packages wordnet-base and wordnet-sense-index (`make setup`)"
        )
    with cache_lock(target / "lexnames"):  # one copy when several processes start at once
        if complete():
            return target
        for name in WORDNET_FILES:
            with atomic_path(target / name) as tmp:
                shutil.copyfile(Path(source) / name, tmp)
        lines = [f"{i:02d}\t{entry.split()[0]}\t{entry.split()[1]}" for i, entry in enumerate(LEXNAMES)]
        with atomic_path(target / "lexnames") as tmp:  # last: its presence says the copy is complete
            tmp.write_text("\n".join(lines) + "\n")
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




# ---------------------------------------------------------------- a fast noun index for inference
# NLTK's reader reads every index file when it opens (~10 s): too slow for a predict call. The
# nouns the lemmatizer and the object lookup need are copied once into an SQLite file beside the
# corpus (built on first use, about 25 s; `make setup` builds it), which opens in milliseconds.
NOUN_INDEX_VERSION = 3  # 3: hypernym lists sorted (deterministic)
# WordNet's noun detachment rules (morphy(7WN)), in NLTK's order
NOUN_SUFFIXES = [("s", ""), ("ses", "s"), ("xes", "x"), ("zes", "z"), ("ches", "ch"), ("shes", "sh"),
                 ("men", "man"), ("ies", "y")]


def noun_index_path(root: Path = NLTK_DATA) -> Path:
    return wordnet_dir(root) / f"graspkit_nouns_v{NOUN_INDEX_VERSION}.sqlite"


def build_noun_index(root: Path = NLTK_DATA) -> Path:
    """Every noun lemma with its synsets in WordNet order and SemCor counts, every noun synset
    with lexname, gloss, examples, (instance) hypernyms and what it is a part of (part
    holonyms), and the noun exception list. Built once, under a file lock: a second process
    that asks meanwhile waits for the first build and reuses it."""
    return cached_file(noun_index_path(root), _write_noun_index)


def _all_noun_synsets(wn):
    """`wn.all_synsets("n")`: NLTK's own parse of each line of data.noun, read with plain file
    reads (NLTK's seekable unicode stream took 12 s of a 30 s build), into NLTK's synset cache."""
    cache = wn._synset_offset_cache["n"]
    with open(wordnet_dir(NLTK_DATA) / "data.noun", encoding="utf-8") as f:
        for line in f:
            if line[0].isspace():  # the licence header
                continue
            offset = int(line.split(" ", 1)[0])
            if offset not in cache:
                cache[offset] = wn._synset_from_pos_and_line("n", line)
            yield cache[offset]


def _write_noun_index(tmp: Path) -> None:
    import sqlite3

    print("building the WordNet noun index (once, about 25 s)...", file=sys.stderr)
    wn = load_wordnet()
    # SemCor counts by sense key, read once: NLTK's Lemma.count() binary-searches cntlist.rev
    # on every call, 110 s of the build (same values: the file's keys are unique).
    counts = {}
    with open(wordnet_dir(NLTK_DATA) / "cntlist.rev", encoding="utf-8") as f:
        for line in f:
            key, _, count = line.rstrip("\n").rpartition(" ")
            counts.setdefault(key.split(" ", 1)[0], int(count))
    # (instance) hypernyms and holonyms sorted: NLTK keeps pointers in a set, whose order
    # changes with the process's hash seed
    synsets = [(s.name(), s.lexname(), s.definition(), json.dumps(s.examples()),
                json.dumps(sorted(h.name() for h in s.hypernyms() + s.instance_hypernyms())),
                json.dumps(s.lemma_names()), json.dumps(sorted(h.name() for h in s.part_holonyms())))
               for s in _all_noun_synsets(wn)]
    lemmas = [(lemma, rank, s.name(), sum(counts.get(l.key(), 0) for l in s.lemmas() if l.name().lower() == lemma))
              for lemma in wn.all_lemma_names("n") for rank, s in enumerate(wn.synsets(lemma, "n"))]
    exceptions = [(form, lemma) for form, lemmas_ in wn._exception_map["n"].items() for lemma in lemmas_]
    db = sqlite3.connect(tmp)
    with db:  # one transaction; the indexes after the inserts
        db.executescript("""
            CREATE TABLE lemma (lemma TEXT, rank INTEGER, synset TEXT, count INTEGER);
            CREATE TABLE synset (name TEXT PRIMARY KEY, lexname TEXT, definition TEXT, examples TEXT,
                                 hypernyms TEXT, lemmas TEXT, part_of TEXT);
            CREATE TABLE exception (form TEXT, lemma TEXT);
        """)
        db.executemany("INSERT INTO synset VALUES (?, ?, ?, ?, ?, ?, ?)", synsets)
        db.executemany("INSERT INTO lemma VALUES (?, ?, ?, ?)", lemmas)
        db.executemany("INSERT INTO exception VALUES (?, ?)", exceptions)
        db.execute("CREATE INDEX lemma_index ON lemma (lemma)")
        db.execute("CREATE INDEX exception_index ON exception (form)")
    db.close()


@functools.lru_cache(maxsize=1)
def noun_index():
    """The noun index, opened read-only (built first if missing)."""
    import sqlite3

    path = noun_index_path()
    if not path.is_file():
        build_noun_index()
    return sqlite3.connect(f"file:{path}?mode=ro", uri=True, check_same_thread=False)


def is_noun(form: str) -> bool:
    return noun_index().execute("SELECT 1 FROM lemma WHERE lemma = ? LIMIT 1", (form,)).fetchone() is not None


def morphy_noun(form: str) -> str | None:
    """WordNet's base form of a noun (NLTK's `morphy(form, "n")`, on the index): the form
    itself or its exception-list lemmas if it has any, else the form and the forms the
    detachment rules give once; the first that is a noun."""
    def known(forms):
        out = []
        for f in forms:
            if f not in out and is_noun(f):
                out.append(f)
        return out

    def rules(forms):
        return [f[: -len(old)] + new for f in forms for old, new in NOUN_SUFFIXES if f.endswith(old)]

    exc = [r[0] for r in noun_index().execute("SELECT lemma FROM exception WHERE form = ?", (form,))]
    if exc:
        found = known([form] + exc)
        return found[0] if found else None
    found = known([form] + rules([form]))
    return found[0] if found else None


def noun_synsets(lemma: str) -> list[dict]:
    """The noun senses of `lemma` in WordNet order: name, lexname, definition, examples,
    hypernyms, lemma names and the SemCor count of this lemma in the sense."""
    rows = noun_index().execute(
        "SELECT s.name, s.lexname, s.definition, s.examples, s.hypernyms, s.lemmas, l.count, s.part_of FROM lemma l "
        "JOIN synset s ON s.name = l.synset WHERE l.lemma = ? ORDER BY l.rank", (lemma,)).fetchall()
    return [_row(r) for r in rows]


def synset(name: str) -> dict | None:
    row = noun_index().execute("SELECT name, lexname, definition, examples, hypernyms, lemmas, 0, part_of FROM synset "
                               "WHERE name = ?", (name,)).fetchone()
    return _row(row) if row else None


def _row(r) -> dict:
    return {"name": r[0], "lexname": r[1], "definition": r[2], "examples": json.loads(r[3]),
            "hypernyms": json.loads(r[4]), "lemmas": json.loads(r[5]), "count": int(r[6]), "part_of": json.loads(r[7])}


if __name__ == "__main__":
    print(prepare_wordnet())
    print(build_noun_index())
