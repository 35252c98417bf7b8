# Local parallel sweeps: Hydra's joblib launcher (processes). Each job runs its own A3C
# workers, so keep n_jobs x rl.a3c.processes near the number of cores.
defaults:
  - joblib
n_jobs: 2
backend: loky
prefer: processes
