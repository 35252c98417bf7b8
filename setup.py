"""Builds dem_core (C++/CMake) and places the shared library inside afrlift.dem; ships conf/.

`pip install -e .` and `pip install .` both run CMake; the library is loaded by the cffi
bridge in ABI mode, so it is not a Python extension module, only shipped like one.

The Hydra configs stay at the top of the source tree (``conf/``). A wheel carries a copy as the
package ``orchestrator.conf``, which the app finds through Hydra's package search path
(``pkg://orchestrator.conf``); an editable install reads ``conf/`` in place.
"""
import os
import pathlib
import shutil
import subprocess

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

ROOT = pathlib.Path(__file__).resolve().parent


class CMakeLibrary(Extension):
    def __init__(self, name: str) -> None:
        super().__init__(name, sources=[])


class BuildWithCMake(build_ext):
    def build_extension(self, ext: Extension) -> None:
        build_dir = pathlib.Path(os.environ.get("AFRLIFT_BUILD_DIR", ROOT / "build"))
        build_type = os.environ.get("AFRLIFT_BUILD_TYPE", "Release")
        subprocess.check_call(["cmake", "-S", str(ROOT), "-B", str(build_dir),
                               f"-DCMAKE_BUILD_TYPE={build_type}"])
        jobs = str(os.cpu_count() or 2)
        subprocess.check_call(["cmake", "--build", str(build_dir), "--target", "dem_core",
                               "-j", jobs])
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        # Copy beside and rename: a process that has the old library mapped keeps its copy
        # instead of crashing when the file under it is rewritten.
        tmp = target.with_name(target.name + ".tmp")
        shutil.copyfile(build_dir / "libdem_core.so", tmp)
        os.replace(tmp, target)
        shutil.copyfile(ROOT / "dem_core" / "include" / "dem_core.h",
                        target.parent / "dem_core.h")


class BuildPyWithConf(build_py):
    """build_py, plus conf/ copied in as the package ``orchestrator.conf`` (YAML files only)."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return   # an editable install reads conf/ from the source tree
        target = pathlib.Path(self.build_lib) / "orchestrator" / "conf"
        if target.exists():
            shutil.rmtree(target)
        for src in sorted((ROOT / "conf").rglob("*.yaml")):
            dst = target / src.relative_to(ROOT / "conf")
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, dst)
        # importlib.resources (Hydra's pkg:// source) needs a regular package to start from.
        (target / "__init__.py").write_text(
            '"""The Hydra configs of afrlift (a copy of the source tree\'s conf/)."""\n',
            encoding="utf-8")


setup(ext_modules=[CMakeLibrary("afrlift.dem._dem_core")],
      cmdclass={"build_ext": BuildWithCMake, "build_py": BuildPyWithConf})
