# 3D grasp typing (Cognitive grasp planning, eigenshapes) on rendered captures of real YCB meshes.
name: shape3d
runner:
  _target_: graspkit.tasks.shape3d.runner.Shape3DTask
  seen:  # one random capture of every object held out per repeat
    n_repeats: 2
    seed: ${seed}
  unseen:  # stratified group k-fold: test objects never seen in training
    n_splits: 4
    seed: ${seed}
protocol: null  # the runner holds both protocols
optimized_metric: eval/acc_unseen_mean
