"""A VTK time series of a simulation: one XML file per frame and a ``.pvd`` collection each for
particles and meshes, carrying the simulated time of every file.

ParaView opens ``<prefix>_particles.pvd`` as one dataset whose time steps are the simulation's
times (not frame numbers)::

    series = VtkSeries("out/drum")
    for _ in range(100):
        sim.step(500)
        series.write(sim)        # out/drum_00000_particles.vtp, ..., out/drum_particles.pvd

The collections are rewritten (temp file + rename) after every frame, so a run stopped at any
point leaves a valid series of the frames written so far.
"""
from __future__ import annotations

import os
import pathlib
from xml.sax.saxutils import quoteattr

from afrlift._atomic import write_text_atomic

_KINDS = ("particles", "meshes")


class VtkSeries:
    """Frames ``<prefix>_<k:05d>_{particles,meshes}.<fmt>`` and their ``<prefix>_*.pvd``."""

    def __init__(self, prefix: str | os.PathLike, fmt: str = "vtp") -> None:
        if fmt not in ("vtp", "vtu"):
            raise ValueError(f"VtkSeries fmt = {fmt!r}; allowed: 'vtp', 'vtu'")
        self.prefix = pathlib.Path(prefix)
        self.fmt = fmt
        self.entries: list[tuple[float, dict[str, str]]] = []

    def collection(self, kind: str) -> pathlib.Path:
        """Path of the ``.pvd`` of ``kind`` ('particles' or 'meshes')."""
        return self.prefix.with_name(f"{self.prefix.name}_{kind}.pvd")

    def write(self, sim, index: int | None = None) -> tuple[str, str]:
        """Write the current frame of ``sim`` (number ``index``, default the next one) and update
        both collections; returns the two frame paths."""
        k = len(self.entries) if index is None else int(index)
        stem = self.prefix.with_name(f"{self.prefix.name}_{k:05d}")
        parts, meshes = sim.write_vtk(stem, fmt=self.fmt)
        self.entries.append((float(sim.time), {"particles": parts, "meshes": meshes}))
        for kind in _KINDS:
            self._write_collection(kind)
        return parts, meshes

    def _write_collection(self, kind: str) -> None:
        pvd = self.collection(kind)
        rows = "".join(
            f'    <DataSet timestep="{t!r}" group="" part="0" '
            f'file={quoteattr(os.path.relpath(files[kind], pvd.parent))}/>\n'
            for t, files in self.entries)
        write_text_atomic(pvd, '<?xml version="1.0"?>\n'
                               '<VTKFile type="Collection" version="1.0">\n  <Collection>\n'
                               f'{rows}  </Collection>\n</VTKFile>\n')
