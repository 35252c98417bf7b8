"""The bucket elevator: scene, materials, PSD, infeed, theory, one measurement, outcome store.

Typical use::

    from afrlift.elevator import MeasurementRequest, OutcomeStore, SceneConfig, MaterialConfig, PSD
    req = MeasurementRequest(scene=SceneConfig(), material=MaterialConfig(), psd=PSD(), speed=1.2)
    record = OutcomeStore("outcomes").get_or_run(req)      # RunRecord
    record.outlet_share, record.fallback_share, record.frames
"""
from afrlift.elevator.frames import WindowFrame, WindowGeometry
from afrlift.elevator.infeed import Infeed
from afrlift.elevator.bulk_material import MaterialConfig
from afrlift.elevator.wall_material import WallConfig
from afrlift.elevator.psd import PSD
from afrlift.elevator.record import RECORD_VERSION, RecordError, RunRecord
from afrlift.elevator.request import CODE_VERSION, DemNumerics, MeasurementRequest
from afrlift.elevator.scene_config import SceneConfig
from afrlift.elevator.store import OutcomeStore
from afrlift.elevator.store_measure import StoreMeasure

__all__ = ["CODE_VERSION", "DemNumerics", "Infeed", "MaterialConfig", "MeasurementRequest",
           "OutcomeStore", "PSD", "RECORD_VERSION", "RecordError", "RunRecord", "SceneConfig",
           "StoreMeasure", "WallConfig", "WindowFrame", "WindowGeometry"]
