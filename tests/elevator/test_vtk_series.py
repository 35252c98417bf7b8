"""A measurement's VTK time series: one file pair per 0.1 s, .pvd collections with the simulated
times, and the same record as a run without VTK (writing files does not touch the physics)."""
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from afrlift.elevator import PSD, MeasurementRequest, DemNumerics, SceneConfig
from afrlift.elevator.measure import run_measurement


def test_measurement_writes_a_series_with_its_times_and_the_same_record(tmp_path):
    vtk = pytest.importorskip("vtk")
    req = MeasurementRequest(scene=SceneConfig(buckets_measured=1), speed=1.5,
                             psd=PSD(fractions=(0.55, 0.4, 0.05)),
                             dem=DemNumerics(frames_per_bucket=2))
    fills = tmp_path / "fills"
    plain = run_measurement(req, cache_dir=fills)
    rec = run_measurement(req, cache_dir=fills, vtk_prefix=str(tmp_path / "vtk" / "head"),
                          vtk_interval=0.1)
    np.testing.assert_array_equal(rec.outlet_mass, plain.outlet_mass)
    np.testing.assert_array_equal(rec.fallback_mass, plain.fallback_mass)
    for kind in ("particles", "meshes"):
        rows = ET.parse(tmp_path / "vtk" / f"head_{kind}.pvd").getroot().iter("DataSet")
        times = []
        for row in rows:
            times.append(float(row.get("timestep")))
            reader = vtk.vtkXMLPolyDataReader()
            reader.SetFileName(str(tmp_path / "vtk" / row.get("file")))
            reader.Update()
            assert reader.GetErrorCode() == 0
            t_file = reader.GetOutput().GetFieldData().GetArray("TimeValue").GetValue(0)
            assert t_file == times[-1]
        assert len(times) >= 3 and np.all(np.diff(times) > 0.09)
