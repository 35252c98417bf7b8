"""``StoreMeasure``: an operating state and a belt speed -> the run record, through the store.

The belt speed's one path from a controller to the DEM core: ``StoreMeasure(context, speed)``
builds the :class:`MeasurementRequest` (scene, the context's material and PSD, infeed, speed,
seed, DEM numerics) and asks :meth:`OutcomeStore.get_or_run` for its record, which is read
from disk or simulated once (``afrlift.elevator.measure.run_measurement`` -> ``afrlift.dem``).
It is picklable, so every worker process measures through the same store.

A context is anything with ``material`` (a name), ``psd`` (mass fractions over ``radii``) and
``infeed_rate`` [m/s], such as ``afrlift.control.ElevatorContext``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, Sequence

from afrlift.elevator.infeed import Infeed
from afrlift.elevator.bulk_material import MaterialConfig
from afrlift.elevator.psd import PSD
from afrlift.elevator.record import RunRecord
from afrlift.elevator.request import DemNumerics, MeasurementRequest
from afrlift.elevator.scene_config import SceneConfig
from afrlift.elevator.store import OutcomeStore


class OperatingState(Protocol):
    material: str
    psd: Sequence[float]
    infeed_rate: float


@dataclass(frozen=True)
class StoreMeasure:
    """``measure(context, speed) -> RunRecord`` through the outcome store at ``store_root``."""

    store_root: str
    scene: SceneConfig
    materials: tuple[tuple[str, MaterialConfig], ...]
    """(name, MaterialConfig) pairs; a context's material picks one by name."""
    radii: tuple[float, ...]
    dem: DemNumerics
    seed: int = 0

    def request(self, context: OperatingState, speed: float) -> MeasurementRequest:
        mats = dict(self.materials)
        if context.material not in mats:
            raise ValueError(f"context material {context.material!r} has no material config; "
                             f"allowed: {sorted(mats)}")
        return MeasurementRequest(scene=self.scene, material=mats[context.material],
                                  psd=PSD(fractions=tuple(context.psd), radii=self.radii, basis="mass"),
                                  infeed=Infeed(float(context.infeed_rate), "m/s"),
                                  speed=round(float(speed), 6), seed=self.seed, dem=self.dem)

    def __call__(self, context: OperatingState, speed: float) -> RunRecord:
        return OutcomeStore(self.store_root).get_or_run(self.request(context, speed))

    def cached(self, context: OperatingState, speed: float) -> bool:
        return self.request(context, speed) in OutcomeStore(self.store_root)
