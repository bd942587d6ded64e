name: text_cnn
task: text
paper: {cv/acc_lenient_mean: 0.75}
# Trained on single source descriptions (data.train_documents, below: ~9 short samples per
# object; the paper does not say what its CNN's training documents were) for 10 epochs: 0.726
# over the paper's 10 repeats, where whole-object documents for 30 epochs scored 0.643.
# On the same 3 repeats (task.protocol.n_repeats=3): sources 0.720, + an ensemble of 3
# (model.module.members=3) 0.713, + vote-fraction targets (data.vote_targets=true) 0.707;
# whole documents 0.627, with members=3 0.673, with vote targets and members=5 0.690.
train_documents: sources  # read by conf/data/text_grasps.yaml
max_epochs: 10  # read by conf/trainer/default.yaml
# A partial LightningModule: each fold completes it with its embedding matrix and class count.
module:
  _target_: models.text_cnn.TextCNNModule
  _convert_: all
  _partial_: true
  channels: 64
  kernel_size: 3
  hidden: [64, 32]
  dropout: 0.3
  lr: 0.002
  weight_decay: 0.0
  freeze_embedding: false
  pool: max  # or max_mean (beyond the paper)
  token_dropout: 0.0
  members: 1  # > 1: an ensemble of independently initialised nets, mean sigmoid score
