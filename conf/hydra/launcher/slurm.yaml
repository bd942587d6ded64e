# SLURM clusters through submitit: every sweep job becomes a SLURM job.
#   python train.py -m experiment=paper_scene hydra/launcher=slurm hydra.launcher.partition=gpu
# With trainer=ddp, SLURM starts the ranks itself (tasks_per_node = GPUs per node), so Lightning
# does not re-launch the script:
#   python train.py -m model=crop_cnn task=scene trainer=ddp trainer.devices=4 trainer.num_nodes=2 \
#     hydra/launcher=slurm hydra.launcher.gpus_per_node=4 hydra.launcher.tasks_per_node=4 hydra.launcher.nodes=2
defaults:
  - submitit_slurm

partition: null  # your cluster's partition
timeout_min: 180
nodes: 1
tasks_per_node: 1
cpus_per_task: 8
gpus_per_node: 0
mem_gb: 32
array_parallelism: 64
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
setup:
  - export OMP_NUM_THREADS=${hydra.launcher.cpus_per_task}
