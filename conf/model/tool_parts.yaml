# The tool part model (models/tool_parts.py): a PointNet segmenter, use / handover / neither per point.
# Its planner: python simulate.py -m experiment=sim_tools planner=EXPORT (each tool by the fold net that never saw it).
name: tool_parts
task: grasp6d
task_config: tool_parts  # composed as task=tool_parts (conf/task/tool_parts.yaml), not the grasp6d nets' task config
description: "PointNet segmenter of real tools' observed clouds: use, handover or neither per point (folds by tool)"
paper: {}  # no published per-point figures on these tools
smoke:  # the contract test's tiny run
  - "data.tools=[Hammer,Screwdriver,Pliers,Box_Wrench]"
  - data.poses=1
  - data.views=[side]
  - data.jobs=1
  - data.batch_size=2
  - data.points=256
  - task.protocol.n_splits=2
  - "data.cache_dir=${paths.root_dir}/.cache/tool_parts_tests"
contract_test: slow  # its contract fit renders four tools in physics first: make test only
max_epochs: 30
module:
  _target_: models.tool_parts.ToolPartsModule
  _convert_: all
  _partial_: true
  widths: [32, 64, 128]  # the per-point MLP's layers; the last is max-pooled into the cloud's feature
  head: 128  # the per-point head's hidden layer (then head / 2)
  dropout: 0.1
  lr: 0.003  # peak of the one-cycle schedule (AdamW)
  weight_decay: 0.0001
  class_weights: null  # cross-entropy weight per region (neither, use, handover); null: equal
