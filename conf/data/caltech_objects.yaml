# Caltech-101 subset (cup, laptop, cellphone, scissors, stapler, wrench); any class-per-folder
# root works, e.g. root=/data/101_ObjectCategories classes=[cup,laptop,...].
_target_: datamodules.scene.SceneImageDataModule
task: scene
description: "Caltech-101: cup, laptop, cellphone, scissors, stapler, wrench (default)"  # one line for train.py --help
name: caltech_objects
root: ${paths.data_dir}/caltech101_subset
classes: null  # null = every class folder
image_size: ${oc.select:model.input_size,64}  # CNN input side (pixels): the model config's input_size
max_side: 256  # images are kept at most this large (BoVW works at this size)
keep_aspect: true  # CNN input: letterboxed to image_size (false: stretched to the square)
batch_size: 16  # crop CNN: ~10 steps per epoch on Caltech's 162 training images
# none: whole images (the paper's classifier training); edge: crop each image to what the
# paper's edge segmentation finds first, as predict.py does with objects in a scene.
segment: none
segmentation: ${task.runner.segmentation.edge}
crop_margin: ${task.runner.segmentation.crop_margin}
val_fraction: 0.0
seed: ${seed}
