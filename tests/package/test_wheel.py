"""The wheel is a working install: built from the source distribution, installed into a fresh
virtual environment with pip's normal dependency resolution, and run from an empty directory.

Slow (a C++ build, a venv, a tiny end-to-end run: a few minutes on two cores). torch is
installed first at the version this interpreter has, so pip takes the build already on the
machine's index instead of resolving another.
"""
import ast
import json
import os
import pathlib
import subprocess
import sys
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.slow


def _run(args, **kw):
    out = subprocess.run([str(a) for a in args], capture_output=True, text=True, **kw)
    assert out.returncode == 0, f"{args}\n{out.stdout[-3000:]}\n{out.stderr[-3000:]}"
    return out


def _clean_env(**extra) -> dict:
    """The environment without anything that would point the install back at the source tree."""
    drop = {"PYTHONPATH", "AFRLIFT_DEM_LIB", "AFRLIFT_CONF", "AFRLIFT_CACHE", "AFRLIFT_BUILD_DIR",
            "VIRTUAL_ENV"}
    return {**{k: v for k, v in os.environ.items() if k not in drop}, **extra}


def tiny_overrides() -> list[str]:
    """``TINY`` of tests/orchestrator/conftest.py (read, not imported: conftest modules share
    one module name)."""
    tree = ast.parse((ROOT / "tests" / "orchestrator" / "conftest.py").read_text())
    (node,) = [n for n in tree.body if isinstance(n, ast.Assign)
               and getattr(n.targets[0], "id", "") == "TINY"]
    return list(ast.literal_eval(node.value))


def test_wheel_installs_into_a_fresh_venv_and_runs_the_wood_experiment(tmp_path):
    pytest.importorskip("build")
    torch = pytest.importorskip("torch")
    dist = tmp_path / "dist"
    # sdist first, then the wheel from the unpacked sdist: MANIFEST.in is tested too.
    _run([sys.executable, "-m", "build", "--no-isolation", "--skip-dependency-check",
          "--outdir", dist, ROOT], env=_clean_env(), timeout=1800)
    (wheel,) = dist.glob("afrlift-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "orchestrator/conf/config.yaml" in names
    assert "orchestrator/conf/hydra/help/afrlift.yaml" in names
    assert any(n.startswith("afrlift/dem/_dem_core") and n.endswith(".so") for n in names)

    venv = tmp_path / "venv"
    _run([getattr(sys, "_base_executable", sys.executable), "-m", "venv", venv], timeout=600)
    pip = [venv / "bin" / "python", "-m", "pip", "install", "--disable-pip-version-check"]
    _run([*pip, f"torch=={torch.__version__.split('+')[0]}"], env=_clean_env(), timeout=1800)
    _run([*pip, wheel], env=_clean_env(), timeout=1800)

    work = tmp_path / "empty"
    work.mkdir()
    py = venv / "bin" / "python"
    where = _run([py, "-c", "import afrlift.dem._library as l, orchestrator.__main__ as m; "
                            "print(l.LIBRARY_PATH); print(m.config_path())"],
                 cwd=work, env=_clean_env(), timeout=300).stdout.split()
    assert where[0].startswith(str(venv)) and where[1] == "pkg://orchestrator.conf"
    if (ROOT / "conf" / "scale" / "test.yaml").exists():
        overrides = ["scale=test"]
    else:   # the tiny sizes of the pipeline tests
        overrides = tiny_overrides()
    run = subprocess.run([py, "-m", "orchestrator", "+experiment=wood", *overrides], cwd=work,
                         env=_clean_env(), capture_output=True, text=True, timeout=1800)
    assert run.returncode == 0, run.stderr[-4000:]
    (metrics,) = work.glob("outputs/wood/*/metrics.json")
    summary = json.loads(metrics.read_text())
    assert summary["experiment"] == "wood" and summary["metric_name"] == "success_rate"
    assert 0.0 <= summary["metric"] <= 1.0
    assert (metrics.parent / "report.html").is_file()
    assert any((work / ".cache" / "afrlift" / "outcomes").rglob("*.npz"))   # the default cache
