"""The app's command line: its own --help (without importing the pipeline), where it finds the
configs, and the error that names the pip package of a missing Hydra launcher plugin."""
import importlib.util
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

_HELP_AND_MODULES = """
import runpy, sys
sys.argv = ["orchestrator", "--help"]
try:
    runpy.run_module("orchestrator", run_name="__main__", alter_sys=True)
except SystemExit as exc:
    assert not exc.code, exc.code
print("HEAVY-MODULES", sorted(m for m in ("torch", "scipy", "cv2", "sklearn") if m in sys.modules))
"""


def _env(**extra):
    env = {k: v for k, v in os.environ.items() if k != "AFRLIFT_CONF"}
    return {**env, "PYTHONPATH": str(ROOT / "python"), **extra}


def test_help_describes_the_app_its_experiments_and_overrides_without_importing_torch(tmp_path):
    out = subprocess.run([sys.executable, "-c", _HELP_AND_MODULES], cwd=tmp_path, env=_env(),
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    text = out.stdout
    assert text.startswith("afrlift: a DEM simulation of a bucket elevator")
    for experiment in sorted(p.stem for p in (ROOT / "conf" / "experiment").glob("*.yaml")):
        assert f"\n  {experiment} " in text, experiment              # the experiments table
    for override in ("scale=laptop|full", "stages=[", "vision.mask_source=truth",
                     "paths.cache_dir=DIR", "hydra/launcher=local|slurm"):
        assert override in text
    assert "Powered by Hydra" not in text                             # not Hydra's default text
    assert "HEAVY-MODULES []" in text                                 # torch, scipy: imported lazily


def test_source_tree_configs_are_used_when_no_package_ships_them():
    from orchestrator.__main__ import SOURCE_CONF, config_path
    assert importlib.util.find_spec("orchestrator.conf") is None
    assert config_path() == str(SOURCE_CONF) and (SOURCE_CONF / "config.yaml").is_file()


def test_missing_launcher_plugin_names_the_package_to_install(tmp_path):
    if importlib.util.find_spec("hydra_plugins.hydra_rq_launcher") is not None:
        pytest.skip("hydra-rq-launcher is installed here")
    conf = tmp_path / "conf"
    shutil.copytree(ROOT / "conf", conf)
    (conf / "hydra" / "launcher" / "queue.yaml").write_text("defaults:\n  - rq\n")
    from orchestrator.__main__ import missing_launcher_plugin
    message = missing_launcher_plugin(["+experiment=wood", "hydra/launcher=queue"], str(conf))
    assert message == ("hydra/launcher=queue needs Hydra's 'rq' launcher plugin, which is not "
                       "installed: pip install hydra-rq-launcher")
    assert missing_launcher_plugin(["hydra/launcher=local"], str(conf)) is None   # joblib: a dependency
    out = subprocess.run([sys.executable, "-m", "orchestrator", "-m", "+experiment=reward_sweep",
                          "hydra/launcher=queue"], cwd=tmp_path,
                         env=_env(AFRLIFT_CONF=str(conf)), capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 2
    assert "pip install hydra-rq-launcher" in out.stderr
