name: text_cnn
task: text
paper: {cv/acc_lenient_mean: 0.75}
# 128 filters, dropout 0.5, 60 epochs: +5 points over 64/0.3/30 under the paper's protocol
# (3 repeats: 0.697 vs 0.645); max+mean pooling, word dropout, per-source samples did not help.
max_epochs: 60
# A partial LightningModule: each fold completes it with its embedding matrix and class count.
module:
  _target_: models.text_cnn.TextCNNModule
  _convert_: all
  _partial_: true
  channels: 128
  kernel_size: 3
  hidden: [64, 32]
  dropout: 0.5
  lr: 0.002
  weight_decay: 0.0
  freeze_embedding: false
