"""The pipeline: the stages as typed functions over the library.

``fill`` -> ``dataset`` -> ``segmenter`` -> ``a3c`` (agent) -> ``evaluate`` -> ``sweep`` ->
report. Each stage module has ``run(inputs, config, cache) -> <Stage>Result``, a frozen
dataclass that saves to and loads from JSON; :mod:`afrlift.pipeline.stages` holds the order,
:mod:`afrlift.pipeline.plan` the typed configs of a whole run (:class:`Plan`),
:mod:`afrlift.pipeline.cache` the one content-key scheme and the build-once and link-or-copy
helpers, :mod:`afrlift.pipeline.figures` and :mod:`afrlift.pipeline.report` every figure and
the HTML report. This package imports every stage before it and none imports it; it never
imports Hydra.
"""


def __getattr__(name: str):
    # Imported on first use, so that the configs (and the app's --help) load without torch.
    if name == "Cache":
        from afrlift.pipeline.cache import Cache
        return Cache
    if name == "Plan":
        from afrlift.pipeline.plan import Plan
        return Plan
    raise AttributeError(f"module 'afrlift.pipeline' has no attribute {name!r}")


__all__ = ["Cache", "Plan"]
