# @package _global_
# The paper's experiment: every text model, stratified 10-fold CV repeated 10 times.
#   python train.py -m experiment=paper_text
defaults:
  - override /task: text
  - override /data: text_grasps

hydra:
  sweeper:
    params:
      model: text_nb,text_bm25,text_svm,text_cnn,text_svm_glove

task:
  protocol:
    n_repeats: 10
