# TrashNet subset (glass bottles and jars, metal cans, plastic) on white posterboard;
# the full TrashNet dataset-resized folders work the same way (root=..., classes=[glass,metal,plastic]).
_target_: datamodules.scene.SceneImageDataModule
task: scene
description: "TrashNet: glass, metal, plastic on white posterboard"  # one line for train.py --help
name: trashnet
root: ${paths.data_dir}/trashnet_subset
classes: null  # null = every class folder
image_size: ${oc.select:model.input_size,64}  # CNN input side (pixels): the model config's input_size
max_side: 256  # images are kept at most this large (BoVW works at this size)
keep_aspect: true  # CNN input: letterboxed to image_size (false: stretched to the square)
batch_size: 16  # crop CNN: as chosen on Caltech (conf/data/caltech_objects.yaml)
# none: whole images (the paper's classifier training); edge: crop each image to what the
# paper's edge segmentation finds first, as predict.py does with objects in a scene.
segment: none
segmentation: ${task.runner.segmentation.edge}
crop_margin: ${task.runner.segmentation.crop_margin}
val_fraction: 0.0
seed: ${seed}
