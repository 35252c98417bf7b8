"""The Hydra app of afrlift: ``python -m orchestrator +experiment=wood``.

Only this package imports Hydra and OmegaConf; the library (``afrlift``) runs without them.
:func:`run` is the whole run (config -> the library's typed configs -> the stage loop ->
report) and returns the metric a multirun sweep reads.
"""
from orchestrator.pipeline import run, run_stages

__all__ = ["run", "run_stages"]
