"""Loads the dem_core shared library with cffi in ABI mode and checks its ABI version."""
from __future__ import annotations

import glob
import os
import pathlib

import cffi

from afrlift.dem._cdef import CDEF

ABI_VERSION = 2

# OpenMP threads that spin at barriers without end starve each other when the cores are shared
# (many simulations side by side, as A3C runs them): 2 threads measured up to 50x slower than 1.
# Threads that sleep at once pay a wake-up at every barrier: 2 threads gave only 1.5x at 50 000
# particles on idle cores. A short spin (GOMP_SPINCOUNT iterations, some microseconds) before
# sleeping gives both: 1.9x idle, and a bounded loss (+30 %) when oversubscribed. Set OMP_WAIT_POLICY or
# GOMP_SPINCOUNT to override.
if "OMP_WAIT_POLICY" not in os.environ:
    os.environ.setdefault("GOMP_SPINCOUNT", "5000")

ffi = cffi.FFI()
ffi.cdef(CDEF)

_HERE = pathlib.Path(__file__).resolve().parent


def _candidates() -> list[str]:
    env = os.environ.get("AFRLIFT_DEM_LIB")
    found = [env] if env else []
    found += sorted(glob.glob(str(_HERE / "_dem_core*.so")))
    found += [str(_HERE.parents[2] / "build" / "libdem_core.so")]
    return found


def _load():
    tried = []
    for path in _candidates():
        if path and os.path.exists(path):
            lib = ffi.dlopen(path)
            version = lib.dem_abi_version()
            if version != ABI_VERSION:
                raise ImportError(f"dem_core at {path} has ABI version {version}; this afrlift "
                                  f"needs {ABI_VERSION}: rebuild with `pip install -e .`")
            return lib, path
        tried.append(path)
    raise ImportError("dem_core shared library not found (looked at: " + ", ".join(tried) +
                      "); build it with `pip install -e .` or set AFRLIFT_DEM_LIB")


lib, LIBRARY_PATH = _load()
