"""The paper's text preprocessing: stopword filtering, lemmatization, stemming (each switchable).

A scikit-learn transformer (raw text in, space-joined tokens out), so it is the first step of
every exported text model and `predict.py` needs nothing but the export.

Choices where the paper is silent (all offline, no NLTK downloads):
- tokens are lowercase alphabetic runs (`[a-z]+`, at least 2 letters); NLTK's punkt needs a download;
- stopwords are scikit-learn's English list (318 words); NLTK's list needs a download;
- lemmatization is NLTK's WordNet lemmatizer (WordNet 3.0 from Debian) as nouns, its default,
  since a POS tagger would need a download;
- stemming is NLTK's Porter stemmer.
"""

from __future__ import annotations

import functools
import re

from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.feature_extraction.text import ENGLISH_STOP_WORDS

_LOWER_TOKEN = re.compile(r"[a-z]+")
_ANY_TOKEN = re.compile(r"[A-Za-z]+")


@functools.lru_cache(maxsize=None)
def _lemma(word: str) -> str:
    # = NLTK's WordNetLemmatizer().lemmatize(word) (morphy as a noun), on the project's SQLite
    # noun index: NLTK's reader takes ~10 s to open, the index milliseconds (tested equal)
    from datamodules.wordnet import morphy_noun

    return morphy_noun(word) or word


@functools.lru_cache(maxsize=1)
def _porter():
    from nltk.stem import PorterStemmer

    return PorterStemmer()


@functools.lru_cache(maxsize=None)
def _stem(word: str) -> str:
    return _porter().stem(word)


class TextPreprocessor(BaseEstimator, TransformerMixin):
    def __init__(self, lowercase=True, stopwords=True, lemmatize=True, stem=True, min_token_length=2):
        self.lowercase = lowercase
        self.stopwords = stopwords
        self.lemmatize = lemmatize
        self.stem = stem
        self.min_token_length = min_token_length

    def analyse(self, text: str) -> list[tuple[str, str]]:
        """(token, surface word) pairs; the surface word lets stems be looked up in GloVe."""
        if not isinstance(text, str):
            raise TypeError(f"expected text, got {type(text).__name__}")
        text = text.lower() if self.lowercase else text
        pattern = _LOWER_TOKEN if self.lowercase else _ANY_TOKEN
        out = []
        for word in pattern.findall(text):
            if len(word) < self.min_token_length:
                continue
            if self.stopwords and word.lower() in ENGLISH_STOP_WORDS:
                continue
            token = word
            if self.lemmatize:
                token = _lemma(token)
            if self.stem:
                token = _stem(token)
            out.append((token, word.lower()))
        return out

    def tokens(self, text: str) -> list[str]:
        return [token for token, _ in self.analyse(text)]

    def fit(self, X, y=None):
        return self

    def transform(self, X) -> list[str]:
        return [" ".join(self.tokens(text)) for text in X]
