# Local parallel jobs (Hydra's joblib launcher): python train.py -m ... hydra/launcher=local_parallel
# n_jobs: jobs at a time (each job may itself use several threads: on a small machine keep
# n_jobs x torch threads near the core count).
defaults:
  - joblib

n_jobs: 2
backend: loky
prefer: processes
