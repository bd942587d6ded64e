"""Text -> grasp type (Leveraging Publicly Available Textual Object Descriptions..., IROS 2022)."""

from graspkit.registry import TaskSpec

SPEC = TaskSpec(
    name="text",
    title="text -> grasp type (NB, BM25+, tf-idf SVM, GloVe CNN; the lenient rule)",
    paper="text_based_grasp_prediction.txt",
    inputs=("text", "object"),
    protocol="lenient accuracy, mean ± std over 10 repeats of stratified 10-fold CV",
    trusted_types=(
        "datamodules.text_preprocessing.TextPreprocessor",
        "models.text_classical.NaiveBayesText",
        "models.text_classical.TfidfSVMText",
        "models.text_classical.TfidfGloveSVMText",
        "models.text_classical.BM25PlusText",
        "models.text_classical.BM25PlusClassifier",
        "models.text_classical.MeanEmbedding",
        "rank_bm25.BM25Plus",
        "scipy.sparse._csr.csr_matrix",
    ),
    smoke=("task.protocol.n_repeats=1", "task.protocol.n_splits=2"),
    example="a writing instrument with an ink cartridge and a nib",
)
