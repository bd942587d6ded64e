# Entry config: python train.py [task=text|purpose|scene|shape3d] [model=...] [key=value ...]
defaults:
  - _self_
  - task: text
  - data: ${task}  # each task's default data (conf/data/<task>.yaml)
  - model: ${task}  # each task's default model (conf/model/<task>.yaml)
  - trainer: default
  - callbacks: default
  - logger: default
  - paths: default
  - hydra: default
  - experiment: null
  - hparams_search: null

seed: 42
# The metric train.py returns (what a sweeper optimises); each task names its headline metric.
optimized_metric: ${task.optimized_metric}
# Fit a final model on all data after the protocol and write export/ (export=false in sweeps to save time).
export:
  quantize: null  # int8: the nets' export serves a static INT8 model (model.int8.onnx); fp32; null: the model config's `quantize`
# Each CV split's net also predicts as each of these, on the same test inputs: int8 (its ONNX Runtime
# static INT8 model, calibrated on the split's training inputs), no_tta (without test-time
# augmentation); metrics.json gains <variant>/<metric> beside every figure. E.g. [int8,no_tta]
evaluate_variants: []
# Continue a stopped run in its own folder: python train.py ... resume=true hydra.run.dir=DIR
# (finished splits are read back, the split in training restarts from its last.ckpt).
# A stopped sweep: python train.py -m ... resume=true hydra.sweep.dir=DIR; jobs it had not reached start fresh.
resume: false
split_checkpoint_every: 5  # epochs between a CV split's last.ckpt writes (what resume restarts from)
