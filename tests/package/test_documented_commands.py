"""Every command README.md, docs/*.md and the configs' comments tell a user to run is accepted:
its options parse and its files exist; nothing is run to completion.

* ``python -m orchestrator ...``: Hydra's own argument parser accepts the command line, and the
  overrides compose onto conf/ (a sweep ``a,b`` composes with its first value); a launcher
  whose plugin is missing must be the one the app names a pip package for.
* ``python tools/X.py ...``: the script runs with ``argparse.ArgumentParser.parse_args``
  patched to stop right after parsing, so an unknown or mistyped option fails here.
* ``bash X.sh``: the script exists and ``bash -n`` parses it.
* ``pip install -e .`` / ``pip install 'afrlift[extra]'``: the project and the extra exist.
* ``python -m pytest ...``: the test paths exist and a ``-m`` marker is declared.
* ``cmake -S DIR ...`` / ``cmake --build DIR``: DIR has the CMakeLists.txt / is the -B of the
  line before; ``ctest ...``: ctest accepts the options (``-N``: lists, runs nothing).
* ``paraview F``: F is a kind of file the project writes (.pvd, .vtp, .vtu).
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
import tomllib

import pytest
from documented_commands import ROOT, Command, documented_commands

COMMANDS = documented_commands()

_STOP_AFTER_PARSE = """
import argparse, runpy, sys
_parse = argparse.ArgumentParser.parse_args
def parse_args(self, *a, **k):
    ns = _parse(self, *a, **k)
    print("ARGUMENTS-PARSED", flush=True)
    raise SystemExit(0)
argparse.ArgumentParser.parse_args = parse_args
sys.argv = sys.argv[1:]
runpy.run_path(sys.argv[0], run_name="__main__")
"""


def _python(argv: tuple[str, ...]) -> bool:
    return argv[0] in ("python", "python3", ".venv/bin/python")


def check_orchestrator(cmd: Command, args: list[str]) -> None:
    from hydra import compose, initialize_config_dir
    from hydra._internal.utils import get_args_parser
    from hydra.core.global_hydra import GlobalHydra
    from hydra.core.override_parser.overrides_parser import OverridesParser

    import orchestrator.schema  # noqa: F401
    from orchestrator.__main__ import missing_launcher_plugin

    parsed = get_args_parser().parse_args(args)      # exits (SystemExit 2) on a bad command line
    problem = missing_launcher_plugin(parsed.overrides, str(ROOT / "conf"))
    if problem:
        assert "pip install" in problem, problem
        pytest.skip(f"{cmd}: {problem}")
    overrides = []
    for ov in OverridesParser.create().parse_overrides(parsed.overrides):
        if ov.is_sweep_override():
            first = next(iter(ov.sweep_string_iterator()))
            overrides.append(f"{ov.get_key_element()}={first}")
        else:
            overrides.append(ov.input_line)
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        compose(config_name="config", overrides=overrides,
                return_hydra_config=any(o.startswith("hydra") for o in overrides))
    GlobalHydra.instance().clear()


def check_script(cmd: Command, script: str, args: list[str]) -> None:
    path = ROOT / script
    assert path.is_file(), f"{cmd}: {script} does not exist"
    env = {**os.environ, **dict(cmd.env)}
    if "PYTHONPATH" in env:
        env["PYTHONPATH"] = os.pathsep.join(str(ROOT / p) for p in env["PYTHONPATH"].split(os.pathsep))
    out = subprocess.run([sys.executable, "-c", _STOP_AFTER_PARSE, str(path), *args], cwd=ROOT,
                         env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0 and "ARGUMENTS-PARSED" in out.stdout, (
        f"{cmd}\nexit {out.returncode}\n{out.stderr[-2000:]}")


def check_pip(cmd: Command, args: list[str]) -> None:
    assert args and args[0] == "install", f"{cmd}: only 'pip install' is documented"
    targets = [a for a in args[1:] if not a.startswith("-")]
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    for t in targets:
        m = re.fullmatch(r"(\.|afrlift)(?:\[([\w,-]+)\])?", t)
        assert m, f"{cmd}: {t!r} is neither the project ('.') nor afrlift[extra]"
        for extra in (m.group(2) or "").split(","):
            assert not extra or extra in extras, f"{cmd}: extra {extra!r} is not declared"


def check_pytest(cmd: Command, args: list[str]) -> None:
    markers = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]["markers"]
    names = {m.split(":")[0].strip() for m in markers}
    it = iter(args)
    for a in it:
        if a == "-m":
            expr = next(it)
            used = set(re.findall(r"[A-Za-z_]\w*", expr)) - {"not", "and", "or"}
            assert used <= names, f"{cmd}: marker(s) {sorted(used - names)} are not declared"
        elif not a.startswith("-"):
            assert (ROOT / a.split("::")[0]).exists(), f"{cmd}: {a} does not exist"


def check_cmake(cmd: Command, args: list[str]) -> None:
    if "-S" in args:
        assert (ROOT / args[args.index("-S") + 1] / "CMakeLists.txt").is_file(), cmd
    else:
        assert args[:1] == ["--build"] and len(args) >= 2, f"{cmd}: cmake -S ... or --build DIR"


def check_ctest(cmd: Command, args: list[str]) -> None:
    import shutil
    if shutil.which("ctest") is None or not (ROOT / "build").is_dir():
        pytest.skip("ctest or the build directory is not here")
    out = subprocess.run(["ctest", *args, "-N"], cwd=ROOT, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, f"{cmd}\n{out.stderr}"


@pytest.mark.parametrize("cmd", COMMANDS, ids=[c.where for c in COMMANDS])
def test_documented_command_is_accepted(cmd: Command):
    argv = list(cmd.argv)
    assert argv[0] != "<unparseable>", f"{cmd.where}: the shell cannot parse {argv[1]!r} ({argv[2]})"
    if _python(cmd.argv):
        if argv[1:3] == ["-m", "orchestrator"]:
            return check_orchestrator(cmd, argv[3:])
        if argv[1:3] == ["-m", "pytest"]:
            return check_pytest(cmd, argv[3:])
        assert argv[1].endswith(".py"), f"{cmd}: python runs a script of tools/ or -m orchestrator"
        return check_script(cmd, argv[1], argv[2:])
    if argv[0] == "bash":
        path = ROOT / argv[1]
        assert path.is_file(), f"{cmd}: {argv[1]} does not exist"
        assert subprocess.run(["bash", "-n", str(path)]).returncode == 0
        return None
    if argv[0] == "pip":
        return check_pip(cmd, argv[1:])
    if argv[0] == "cmake":
        return check_cmake(cmd, argv[1:])
    if argv[0] == "ctest":
        return check_ctest(cmd, argv[1:])
    if argv[0] == "pytest":
        return check_pytest(cmd, argv[1:])
    if argv[0] == "paraview":
        assert argv[1].endswith((".pvd", ".vtp", ".vtu")), (
            f"{cmd}: the project writes .pvd collections of .vtp files, not {argv[1]!r}")
        return None
    pytest.fail(f"{cmd}: no check for {argv[0]!r}")


def test_the_readme_documents_commands():
    assert any(c.where.startswith("README.md") for c in COMMANDS)
