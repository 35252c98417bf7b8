# SLURM clusters: Hydra's submitit launcher (pip install hydra-submitit-launcher).
#   python -m orchestrator -m +experiment=reward_sweep hydra/launcher=slurm \
#       hydra.launcher.partition=cpu scale=full
# One job per sweep point; each job gets cpus_per_task cores for its A3C workers / DEM fill.
# The outcome store (paths.store_dir) must be on a shared file system (records are locked
# per key with flock, so jobs fill it together).
defaults:
  - submitit_slurm
timeout_min: 1440
cpus_per_task: 16
mem_gb: 64
nodes: 1
tasks_per_node: 1
gpus_per_node: 0
partition: null
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
