# Beyond the paper: tf-idf + mean GloVe embedding, linear SVM.
task: text
description: "beyond the paper: tf-idf joined with the mean GloVe vector, linear SVM"  # one line for train.py --help
name: text_svm_glove
paper: {}
estimator:
  _target_: models.text_classical.TfidfGloveSVMText
  _convert_: all
  preprocessing: ${data.preprocessing}
  min_df: 2
  C: 1.0
  embeddings: ${data.embeddings}
  embedding_dim: ${data.embedding_dim}
  embedding_weight: 1.0
