# @package _global_
# Grasp labels from physics over several jobs or machines, into one folder (resumable):
#   python simulate.py -m experiment=sim_labels                       # 3 jobs here
#   python simulate.py -m experiment=sim_labels hydra/launcher=slurm  # 3 machines
# One machine: graspkit sim mode=labels labels.shards=30 (the same shards).
mode: labels
labels:
  shards: 10
hydra:
  sweeper:
    params:
      labels.first: 0,10,20
  sweep:
    dir: ${paths.log_dir}/sim_labels_jobs
