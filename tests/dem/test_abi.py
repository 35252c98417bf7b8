"""The cffi bridge and the C header describe the same ABI."""
import pathlib
import re

from afrlift.dem import _cdef
from afrlift.dem._library import ABI_VERSION, lib

HEADER = pathlib.Path(__file__).resolve().parents[2] / "dem_core" / "include" / "dem_core.h"


def _normalise(text: str) -> list[str]:
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return [" ".join(line.split()) for line in text.splitlines() if line.strip()]


def test_cdef_matches_the_header_block():
    header = HEADER.read_text()
    block = header.split("/* CDEF-BEGIN */")[1].split("/* CDEF-END */")[0]
    assert _normalise(block) == _normalise(_cdef.CDEF)


def test_library_reports_the_abi_version_the_bridge_expects():
    assert lib.dem_abi_version() == ABI_VERSION == lib.DEM_ABI_VERSION
