"""``python -m orchestrator +experiment=wood`` (the thin @hydra.main shell around :func:`run`)."""
import logging
import os
import pathlib
import sys

import hydra
from omegaconf import DictConfig

import orchestrator.schema  # noqa: F401  (registers the structured config)
from orchestrator.build import ConfigError
from orchestrator.pipeline import run

CONF_DIR = os.environ.get("AFRLIFT_CONF",
                          str(pathlib.Path(__file__).resolve().parents[2] / "conf"))


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="config")
def main(cfg: DictConfig) -> float:
    try:
        return run(cfg)
    except ConfigError as exc:
        logging.getLogger("orchestrator").error("%s", exc)
        print(f"afrlift: configuration error: {exc}", file=sys.stderr)
        raise SystemExit(2)


if __name__ == "__main__":
    main()
