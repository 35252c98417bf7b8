"""The real ``conf/`` composed outside ``@hydra.main`` (for tools): the schema checks names and
types, the library's configs check ranges, exactly as ``python -m orchestrator`` does.

    plan = compose_plan(["+experiment=sweep", "sweep.material=paper"])
    plan = compose_plan(["~scale", "psd=uniform"])    # the groups as written, no scale applied
"""
from __future__ import annotations

import os
import pathlib

from afrlift.pipeline import Plan

ROOT = pathlib.Path(__file__).resolve().parents[2]


def conf_dir() -> pathlib.Path:
    """``$AFRLIFT_CONF``, else the checkout's ``conf/``."""
    return pathlib.Path(os.environ.get("AFRLIFT_CONF", ROOT / "conf"))


def compose(overrides: list[str]):
    """The composed config (a DictConfig) with Hydra ``overrides``."""
    from hydra import compose as hydra_compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    import orchestrator.schema  # noqa: F401  (registers config_schema)
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
        return hydra_compose(config_name="config", overrides=list(overrides))


def compose_plan(overrides: list[str], base_dir: str | pathlib.Path = ".") -> Plan:
    """The :class:`Plan` of ``overrides`` (relative cache paths start at ``base_dir``)."""
    from omegaconf import OmegaConf
    from orchestrator.build import build_plan
    return build_plan(OmegaConf.to_container(compose(overrides), resolve=True), base_dir)
