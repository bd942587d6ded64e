name: text_cnn
task: text
description: "the paper's GloVe text CNN (an ensemble of 3 nets, 50-d GloVe)"  # one line for train.py --help
paper: {cv/acc_lenient_mean: 0.75}
# Kim-style CNN over GloVe: trains on single source descriptions, reads whole documents at test
# time; an ensemble of `members` nets (records: docs/experiments/text.md).
train_documents: sources  # training samples: sources (one per description), object or object_and_sources
max_epochs: 10  # the trainer's default for this model; trainer.max_epochs=N overrides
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
