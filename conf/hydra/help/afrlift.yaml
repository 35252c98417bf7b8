# The text of `python -m orchestrator --help` (Hydra's hydra/help group; config.yaml selects it).
app_name: afrlift

header: |
  afrlift: a DEM simulation of a bucket elevator for alternative fuels, a camera model of its
  discharge, a segmentation network, a reward from the masks, and an A3C agent that sets the
  belt speed. One command runs the stages, reuses what the cache holds, and writes the
  artifacts, metrics.json and report.html into Hydra's output directory
  (outputs/<experiment>/<date>).

footer: |
  Example: python -m orchestrator +experiment=wood --cfg job   (the configuration of the
  wood study, without running it)

template: |
  ${hydra.help.header}
  Usage:
    python -m orchestrator +experiment=NAME [key=value ...]
    python -m orchestrator +experiment=NAME -m key=a,b,c     (multirun sweep)

  Experiments (+experiment=...):
    wood           the article's wood case: fill, dataset, segmenter, A3C, evaluation, report
    paper          the same for paper waste
    control        the controller study: trained on five PSDs per material, played on
                   Table 4 and on random scenarios against a brute-force sweep
    infeed         belt speed and infeed rate together: a two-action agent beside a 2-D
                   sweep and a pattern search, scored on delivered mass flow [kg/s]
    sweep          speed sweeps of the outcome store (Appendix A): stages fill, sweep, report
    reward_sweep   reward constants over the stored records, run with -m
    monitor        a camera's video (monitor.input, monitor.checkpoint, monitor.window_corners)
                   through the segmenter and Eq. (1): masks, overlay video, per-frame CSV

  Main overrides:
    scale=laptop|full|full_smoke|test   counts and sizes (laptop: two CPU cores; full: the article's)
    stages=[fill,dataset,...]    which stages run (fill, dataset, segmenter, monitor, a3c, dqn,
                                 evaluate, sweep, report; stages=[fill] alone pre-fills the store)
    monitor.input=camera.mp4 'monitor.window_corners=[[x,y],[x,y],[x,y],[x,y]]'
                                 also run the trained segmenter on a camera's frames: Fig. 19's
                                 camera panel in the report (monitor.checkpoint: another net)
    evaluation.dqn_steps=N       steps of the DQN baseline beside A3C (0: off; afrlift[sb3])
    rl.a3c.tensorboard=true      A3C's TensorBoard scalars (afrlift[tensorboard])
    fill.backend=local|ray       where the records are simulated (fill.ray_address=auto|HOST:PORT)
    vision=unet|transunet        segmentation network
    vision.mask_source=truth     reward from the compositor's ground-truth masks (no network)
    material@materials.wood=...  material files (conf/material), psd=... (conf/psd)
    rl.a3c.processes=N           A3C worker processes
    fill.workers=N               processes that fill the outcome store
    paths.cache_dir=DIR          outcome store and caches (default: env AFRLIFT_CACHE, else
                                 .cache/afrlift)
    hydra/launcher=local|slurm   sweep launcher (joblib processes; submitit on SLURM)
    seed=N                       seed of the measurements

  Configuration groups (group=option):
  $APP_CONFIG_GROUPS

  Flags:
    -m, --multirun     one job per combination of comma-separated override values
    -c, --cfg job      print the composed configuration instead of running
    --info defaults    print which config file each group came from
    --hydra-help       Hydra's own help (every flag, the hydra/ groups)

  ${hydra.help.footer}
