# UMD-i (94 tool images, 16 categories) read straight from the vendored zip; the unzipped
# folder or the full UMD dataset (root=/data/UMD/part-affordance-dataset/tools) work the same.
_target_: datamodules.purpose.PurposeDataModule
task: purpose
description: "UMD-i: 94 RGB-D tool images, 16 categories, ranked affordance labels"  # one line for train.py --help
name: umd_i
root: ${paths.data_dir}/umd_i/UMD_i.zip
categories: null  # null = all; or a list, e.g. [hammer, knife, mug]
max_side: 400
use_depth: false  # the CNN's optional fourth input channel
image_size: ${oc.select:model.input_size,64}  # CNN input side: the model config's input_size (the map is predicted at this size, then pooled to the grid)
batch_size: 8
seed: ${seed}
