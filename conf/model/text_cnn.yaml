name: text_cnn
task: text
paper: {cv/acc_lenient_mean: 0.75}
# Tried: 128 filters + dropout 0.5 + 60 epochs scored 0.649 over the paper's 10 repeats (this
# default 0.643) at 4x the time; max+mean pooling, per-source samples, frozen GloVe and no
# stemming, on 1-3 repeats, did not beat that.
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
