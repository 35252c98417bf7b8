# Sweeps on Ray: Hydra's Ray launcher, one Ray task per job. It needs the PyPI packages
# hydra-ray-launcher and cloudpickle>=3, installed together (the launcher pins cloudpickle<3 for its AWS mode; joblib, of the local launcher, needs >=3).
#   python -m orchestrator -m +experiment=reward_sweep hydra/launcher=ray_cluster \
#       hydra.launcher.ray.init.address=auto
# address null starts Ray on this machine; 'auto' or a head's host:port joins a running cluster.
# Each job asks for remote.num_cpus CPUs (its A3C workers, rl.a3c.processes). The jobs read and
# fill the outcome store at paths.store_dir, so on several nodes it must be on a file system they
# share (flock-capable); fill.backend=ray inside a job is not needed there.
defaults:
  - ray
ray:
  init:
    address: null
    include_dashboard: false
  remote:
    num_cpus: 2
    max_retries: 1
