name: text_cnn
task: text
description: "the paper's GloVe text CNN (an ensemble of 3 nets, 50-d GloVe)"  # one line for train.py --help
paper: {cv/acc_lenient_mean: 0.75}
# Trained on single source descriptions (data.train_documents, below: ~9 short samples per
# object; the paper does not say what its CNN's training documents were) for 10 epochs; whole-
# object documents for 30 epochs scored 0.643 over the paper's 10 repeats (members=1 channels=64).
# An ensemble of 3 nets of 32 channels (members, channels below): one 64-channel net's score
# hangs on the seed (10 repeats: 0.726 with seed=42, 0.663 with seed=1, 0.675 with seed=2,
# splits fixed by task.protocol.seed=42). Over those three seeds on 3 repeats the single net
# averages 0.679, this ensemble 0.707 (0.683 / 0.720 / 0.717; 0.705 over six seeds, 42 and
# 1-5); 3 x 64 channels 0.711 and 5 x 32 channels 0.705 cost more for no clear gain.
# README: "The CNN is an ensemble".
train_documents: sources  # read by conf/data/text_grasps.yaml
max_epochs: 10  # read by conf/trainer/default.yaml
# A partial LightningModule: each fold completes it with its embedding matrix and class count.
module:
  _target_: models.text_cnn.TextCNNModule
  _convert_: all
  _partial_: true
  channels: 32  # per member
  kernel_size: 3
  hidden: [64, 32]
  dropout: 0.3
  lr: 0.002
  weight_decay: 0.0
  freeze_embedding: false
  pool: max  # or max_mean (beyond the paper)
  token_dropout: 0.0
  members: 3  # an ensemble of independently initialised nets, mean sigmoid score (1: the paper's single net)
