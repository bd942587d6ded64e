"""The paper's tokenization (datamodules/text_preprocessing.py) without scikit-learn or NLTK's
package import, for a cold text prediction: tokens are lowercase alphabetic runs, stopwords
dropped, nouns lemmatized (WordNet morphy), Porter-stemmed. TextPreprocessor, the scikit-learn
transformer every text model starts with, calls `analyse` here with scikit-learn's stopword list;
a plain-array export carries that list, so predict needs neither library."""

from __future__ import annotations

import functools
import importlib.util
import re
import sys
import types

_LOWER_TOKEN = re.compile(r"[a-z]+")
_ANY_TOKEN = re.compile(r"[A-Za-z]+")


@functools.lru_cache(maxsize=None)
def _lemma(word: str) -> str:
    # = NLTK's WordNetLemmatizer().lemmatize(word) (morphy as a noun), on the project's SQLite
    # noun index: NLTK's reader takes ~10 s to open, the index milliseconds (tested equal)
    from datamodules.wordnet import morphy_noun

    return morphy_noun(word) or word


@functools.lru_cache(maxsize=1)
def porter_stemmer():
    """NLTK's PorterStemmer, the one training used. Loaded from its files where NLTK is not imported
    yet: `import nltk` runs the package's __init__, which imports scipy.stats and about 2 s of
    modules in all (measured with -X importtime) that the stemmer does not use; it needs only
    nltk.redos, nltk.termsec and nltk.stem.api, loaded here under placeholder parents that are
    removed again (a later `import nltk` is the real package)."""
    if "nltk" in sys.modules:
        from nltk.stem import PorterStemmer

        return PorterStemmer()
    spec = importlib.util.find_spec("nltk")
    root = spec.submodule_search_locations[0]
    placeholders = ("nltk", "nltk.stem")
    loaded = ("nltk.redos", "nltk.termsec", "nltk.stem.api")
    try:
        for name in placeholders:
            sys.modules[name] = types.ModuleType(name)
        for name in (*loaded, "nltk.stem.porter"):
            path = f"{root}/{'/'.join(name.split('.')[1:])}.py"
            module_spec = importlib.util.spec_from_file_location(name, path)
            module = importlib.util.module_from_spec(module_spec)
            sys.modules[name] = module
            module_spec.loader.exec_module(module)
        return sys.modules["nltk.stem.porter"].PorterStemmer()
    finally:
        for name in (*placeholders, *loaded, "nltk.stem.porter"):
            sys.modules.pop(name, None)


@functools.lru_cache(maxsize=None)
def _stem(word: str) -> str:
    return porter_stemmer().stem(word)


def analyse(text: str, stop_words, lowercase: bool = True, stopwords: bool = True, lemmatize: bool = True,
            stem: bool = True, min_token_length: int = 2) -> list[tuple[str, str]]:
    """(token, surface word) pairs of `text`; `stop_words`: the words `stopwords=True` drops."""
    if not isinstance(text, str):
        raise TypeError(f"expected text, got {type(text).__name__}")
    text = text.lower() if lowercase else text
    pattern = _LOWER_TOKEN if lowercase else _ANY_TOKEN
    out = []
    for word in pattern.findall(text):
        if len(word) < min_token_length:
            continue
        if stopwords and word.lower() in stop_words:
            continue
        token = word
        if lemmatize:
            token = _lemma(token)
        if stem:
            token = _stem(token)
        out.append((token, word.lower()))
    return out


class Tokenizer:
    """`analyse` / `tokens` with fixed settings (a text export's `preprocessing`) and stop words."""

    def __init__(self, stop_words, **settings):
        self.stop_words, self.settings = frozenset(stop_words), settings

    def analyse(self, text: str) -> list[tuple[str, str]]:
        return analyse(text, self.stop_words, **self.settings)

    def tokens(self, text: str) -> list[str]:
        return [token for token, _ in self.analyse(text)]
