"""The paper's text preprocessing: stopword filtering, lemmatization, stemming (each switchable).

A scikit-learn transformer (raw text in, space-joined tokens out), so it is the first step of
every exported text model and `predict.py` needs nothing but the export. The tokenization itself
is datamodules/text_tokens.py, which a plain-array export's predictor uses without scikit-learn.

Choices where the paper is silent (all offline, no NLTK downloads):
- tokens are lowercase alphabetic runs (`[a-z]+`, at least 2 letters); NLTK's punkt needs a download;
- stopwords are scikit-learn's English list (318 words); NLTK's list needs a download;
- lemmatization is NLTK's WordNet lemmatizer (WordNet 3.0 from Debian) as nouns, its default,
  since a POS tagger would need a download;
- stemming is NLTK's Porter stemmer.
"""

from __future__ import annotations

from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.feature_extraction.text import ENGLISH_STOP_WORDS

from datamodules.text_tokens import analyse


class TextPreprocessor(BaseEstimator, TransformerMixin):
    def __init__(self, lowercase=True, stopwords=True, lemmatize=True, stem=True, min_token_length=2):
        self.lowercase = lowercase
        self.stopwords = stopwords
        self.lemmatize = lemmatize
        self.stem = stem
        self.min_token_length = min_token_length

    def analyse(self, text: str) -> list[tuple[str, str]]:
        """(token, surface word) pairs; the surface word lets stems be looked up in GloVe."""
        return analyse(text, ENGLISH_STOP_WORDS, self.lowercase, self.stopwords, self.lemmatize, self.stem,
                       self.min_token_length)

    def tokens(self, text: str) -> list[str]:
        return [token for token, _ in self.analyse(text)]

    def fit(self, X, y=None):
        return self

    def transform(self, X) -> list[str]:
        return [" ".join(self.tokens(text)) for text in X]
