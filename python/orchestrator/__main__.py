"""``python -m orchestrator +experiment=wood`` (the thin @hydra.main shell around :func:`run`).

The configs are found, in this order, at ``$AFRLIFT_CONF``, in the installed package
``orchestrator.conf`` (a wheel ships ``conf/`` there; Hydra reads it through its package search
path) or at ``conf/`` of the source tree (an editable install or ``PYTHONPATH=python``).

The pipeline (torch, scipy, OpenCV) is imported inside :func:`main`, so ``--help`` and
``--cfg job`` only import Hydra and the config schema.
"""
import importlib.util
import logging
import os
import pathlib
import re
import sys

import hydra
from omegaconf import DictConfig

import orchestrator.schema  # noqa: F401  (registers the structured config)

SOURCE_CONF = pathlib.Path(__file__).resolve().parents[2] / "conf"


def config_path() -> str:
    """Where Hydra reads the configs: a directory or ``pkg://orchestrator.conf``."""
    if os.environ.get("AFRLIFT_CONF"):
        return os.environ["AFRLIFT_CONF"]
    if importlib.util.find_spec("orchestrator.conf") is not None:
        return "pkg://orchestrator.conf"
    return str(SOURCE_CONF)


# Hydra's launcher configs (the ``defaults`` entry of conf/hydra/launcher/<name>.yaml) and the
# plugin that provides each: module under hydra_plugins, and the pip package to install.
LAUNCHER_PLUGINS = {
    "joblib": ("hydra_joblib_launcher", "hydra-joblib-launcher"),
    "submitit_slurm": ("hydra_submitit_launcher", "hydra-submitit-launcher"),
    "submitit_local": ("hydra_submitit_launcher", "hydra-submitit-launcher"),
    "ray": ("hydra_ray_launcher", "hydra-ray-launcher"),
    "ray_aws": ("hydra_ray_launcher", "hydra-ray-launcher"),
    "rq": ("hydra_rq_launcher", "hydra-rq-launcher"),
}


def _launcher_yaml(name: str, conf: str) -> str | None:
    """Text of ``hydra/launcher/<name>.yaml`` in the app's configs (None: not there)."""
    if conf.startswith("pkg://"):
        from importlib.resources import files
        res = files(conf[len("pkg://"):]).joinpath("hydra", "launcher", f"{name}.yaml")
        return res.read_text(encoding="utf-8") if res.is_file() else None
    path = pathlib.Path(conf) / "hydra" / "launcher" / f"{name}.yaml"
    return path.read_text(encoding="utf-8") if path.is_file() else None


def missing_launcher_plugin(argv: list[str], conf: str) -> str | None:
    """The error text when ``hydra/launcher=<name>`` on the command line needs a Hydra plugin
    that is not installed (None when every chosen launcher is available)."""
    for arg in argv:
        m = re.fullmatch(r"hydra/launcher=(\S+)", arg)
        if not m:
            continue
        name = m.group(1)
        text = _launcher_yaml(name, conf)
        bases = re.findall(r"^\s*-\s*(\w+)\s*$", text, flags=re.M) if text else [name]
        for base in bases:
            if base not in LAUNCHER_PLUGINS:
                continue
            module, package = LAUNCHER_PLUGINS[base]
            if importlib.util.find_spec(f"hydra_plugins.{module}") is None:
                return (f"hydra/launcher={name} needs Hydra's '{base}' launcher plugin, which is "
                        f"not installed: pip install {package}")
    return None


@hydra.main(version_base="1.3", config_path=config_path(), config_name="config")
def main(cfg: DictConfig) -> float:
    from orchestrator.build import ConfigError
    from orchestrator.pipeline import run
    try:
        return run(cfg)
    except ConfigError as exc:
        logging.getLogger("orchestrator").error("%s", exc)
        print(f"afrlift: configuration error: {exc}", file=sys.stderr)
        raise SystemExit(2)


if __name__ == "__main__":
    problem = missing_launcher_plugin(sys.argv[1:], config_path())
    if problem:
        print(f"afrlift: {problem}", file=sys.stderr)
        raise SystemExit(2)
    main()
