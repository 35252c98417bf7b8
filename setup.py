"""Builds dem_core (C++/CMake) and places the shared library inside afrlift.dem.

`pip install -e .` and `pip install .` both run CMake; the library is loaded by the cffi
bridge in ABI mode, so it is not a Python extension module, only shipped like one.
"""
import os
import pathlib
import shutil
import subprocess

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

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


setup(ext_modules=[CMakeLibrary("afrlift.dem._dem_core")],
      cmdclass={"build_ext": BuildWithCMake})
