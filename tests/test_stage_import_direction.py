"""Each stage imports only the stages below it (afrlift.dem -> elevator -> vision -> reward ->
control -> pipeline); the shared modules at the package top import no stage; the library never
imports Hydra, OmegaConf or the orchestrator."""
from __future__ import annotations

import ast
import pathlib

import pytest

import afrlift

PKG = pathlib.Path(afrlift.__file__).parent
ORDER = ("dem", "elevator", "vision", "reward", "monitor", "control", "pipeline")
APP = ("hydra", "omegaconf", "orchestrator")


def imported_modules(path: pathlib.Path) -> list[str]:
    names = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.append(node.module)
    return names


def stage_of(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if parts[0] == "afrlift" and len(parts) > 1 and parts[1] in ORDER else None


@pytest.mark.parametrize("stage", ORDER)
def test_stage_imports_only_the_stages_below_it(stage):
    later = set(ORDER[ORDER.index(stage) + 1:])
    files = sorted((PKG / stage).rglob("*.py"))
    assert files, stage
    for path in files:
        for name in imported_modules(path):
            assert stage_of(name) not in later, f"{path.relative_to(PKG)} imports {name}"
            assert not name.startswith(APP), f"{path.relative_to(PKG)} imports {name}"


def test_shared_top_level_modules_import_no_stage():
    for path in PKG.glob("*.py"):
        for name in imported_modules(path):
            assert stage_of(name) is None, f"{path.name} imports {name}"
            assert not name.startswith(APP), f"{path.name} imports {name}"


def test_every_package_is_a_known_stage():
    packages = {p.name for p in PKG.iterdir() if (p / "__init__.py").exists()}
    assert packages == set(ORDER)


def test_the_pipeline_runs_without_hydra_or_the_orchestrator():
    import subprocess
    import sys
    code = ("import sys, afrlift.pipeline.stages, afrlift.pipeline.publish, afrlift.pipeline.report;"
            "bad = [m for m in ('hydra', 'omegaconf', 'orchestrator') if m in sys.modules];"
            "assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)
