# @package _global_
# Scene parsing on cluttered tables, one table (clutter.md, metrics.json):
#   python train.py experiment=scene_clutter
# - segmentation (the rules and the learned segmenter of conf/task/scene.yaml) on rendered tables of
#   held-out YCB meshes, UOIS metrics, on randomized renders of them with held-out sensor models
#   and distractors, and on every real rgbd_tabletop capture;
# - open-set recognition: the Caltech crop CNN, its rejection threshold calibrated on held-out
#   Caltech crops, tested on those and on TrashNet images (classes it has never seen).
defaults:
  - override /task: scene
  - override /data: caltech_objects
  - override /model: crop_cnn

task:
  runner:
    open_set:
      unknown: ${paths.data_dir}/trashnet_subset
    clutter:
      scenes: 40
      heldout_scenes: 40
      segmenters: [depth, learned]
