from datamodules.text_preprocessing import TextPreprocessor


def test_paper_pipeline():
    tokens = TextPreprocessor().tokens("The knives were cutting the apples, a small hand-held stapler!")
    assert tokens == ["knife", "cut", "appl", "small", "hand", "held", "stapler"]


def test_each_step_switchable():
    text = "The knives were cutting apples"
    assert TextPreprocessor(stopwords=False, lemmatize=False, stem=False).tokens(text) == ["the", "knives", "were", "cutting", "apples"]
    assert TextPreprocessor(lemmatize=False, stem=False).tokens(text) == ["knives", "cutting", "apples"]
    assert TextPreprocessor(stem=False).tokens(text) == ["knife", "cutting", "apple"]  # lemmatized as nouns
    assert TextPreprocessor(lemmatize=False).tokens(text) == ["knive", "cut", "appl"]


def test_surface_forms_kept_for_embeddings():
    pairs = TextPreprocessor().analyse("Apples")
    assert pairs == [("appl", "apples")]


def test_transform_is_sklearn_style():
    out = TextPreprocessor().transform(["Small pens", ""])
    assert out == ["small pen", ""]
