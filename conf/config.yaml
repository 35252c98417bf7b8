# afrlift: the whole study of the article as one Hydra app.
#   python -m orchestrator +experiment=wood            (laptop scale, the default)
#   python -m orchestrator +experiment=wood scale=full (the article's sizes)
# Groups mirror the packages: scene, material, psd -> afrlift.elevator; vision -> afrlift.vision;
# reward -> afrlift.reward; rl -> afrlift.control; scale -> laptop | full; experiment -> what differs.
# The schema (orchestrator/schema.py) rejects unknown keys and wrong types when this is composed;
# the library dataclasses reject out-of-range values before any stage starts.
defaults:
  - config_schema
  - _self_
  - scene: elevator
  - material@materials.wood: wood
  - material@materials.paper: paper
  - psd: wood_case
  - vision: unet
  - reward: article
  - rl: a3c
  - scale: laptop
  - override hydra/help: afrlift

experiment_name: default
seed: 0
progress: true
metric: success_rate

infeed:
  value: 0.5          # feed velocity [m/s] (article: 0.5)
  unit: m/s

dem:                  # numerics of one measurement (afrlift.elevator.DemNumerics)
  threads: 1          # one DEM thread per process: the processes are the parallelism

paths:
  cache_dir: ${oc.env:AFRLIFT_CACHE,.cache/afrlift}
  store_dir: ${paths.cache_dir}/outcomes

hydra:
  job:
    name: orchestrator
  run:
    dir: outputs/${afrlift_folder:${experiment_name}}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/${afrlift_folder:${experiment_name}}/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
