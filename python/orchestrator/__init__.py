"""The Hydra app of afrlift: ``python -m orchestrator +experiment=wood``.

Only this package imports Hydra and OmegaConf; the library (``afrlift``) runs without them.
:func:`run` is the whole run (config -> the library's typed configs -> the stage loop ->
report) and returns the metric a multirun sweep reads. It is imported on first use, so the
app's ``--help`` and the config schema do not import the stages (torch, scipy).
"""


def __getattr__(name: str):
    if name in ("run", "run_stages"):
        from orchestrator import pipeline
        return getattr(pipeline, name)
    raise AttributeError(f"module 'orchestrator' has no attribute {name!r}")


__all__ = ["run", "run_stages"]
