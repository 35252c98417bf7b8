"""VTK output read back by VTK's XML readers, pyvista and meshio: positions, integer ids,
meshes, the simulated time of every file in the .pvd collection, and a valid empty frame."""
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from afrlift.dem import Material, Simulation, VtkSeries

vtk = pytest.importorskip("vtk")
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402


class ErrorLog:
    """Collects the messages of VTK's ErrorEvent (a reader's errors do not raise)."""

    def __init__(self, obj) -> None:
        self.messages = []
        obj.AddObserver("ErrorEvent", lambda o, e: self.messages.append(e))
        obj.GetExecutive().AddObserver("ErrorEvent", lambda o, e: self.messages.append(e))


def read_xml(path):
    reader = (vtk.vtkXMLPolyDataReader() if str(path).endswith(".vtp")
              else vtk.vtkXMLUnstructuredGridReader())
    log = ErrorLog(reader)
    reader.SetFileName(str(path))
    reader.Update()
    assert not log.messages and reader.GetErrorCode() == 0
    return reader.GetOutput()


def tilted_floor(sim, mat):
    """Two triangles below the particles: a 0.2 m square floor tilted by 0.1 rad about x."""
    c, s = np.cos(0.1), np.sin(0.1)
    v = np.array([[0, 0, 0], [0.2, 0, 0], [0.2, 0.2 * c, 0.2 * s], [0, 0.2 * c, 0.2 * s]])
    tri = np.array([[0, 1, 2], [0, 2, 3]])
    sim.add_mesh(v, tri, mat)
    return v, tri


@pytest.fixture
def sim():
    s = Simulation(dt=1e-5, domain=((-0.1, -0.1, -0.1), (0.3, 0.3, 0.4)))
    yield s
    s.close()


def test_series_reads_back_with_times_ids_and_meshes(sim, tmp_path):
    mat = sim.add_material(Material(young=5e6, poisson=0.3, density=700.0, restitution=0.4,
                                    friction=0.5))
    verts, tris = tilted_floor(sim, mat)
    sim.insert_box((0.02, 0.02, 0.1), (0.18, 0.18, 0.3), [0.01, 0.005], [0.5, 0.5], mat,
                   mass=0.05, seed=3)
    series = VtkSeries(tmp_path / "run")
    times, atoms = [], []
    for _ in range(3):
        sim.step(200)
        series.write(sim)
        times.append(sim.time)
        atoms.append(sim.extract_atoms())
    # The .pvd collection lists each file with its simulated time.
    pvd = ET.parse(tmp_path / "run_particles.pvd").getroot()
    rows = pvd.find("Collection").findall("DataSet")
    assert [float(r.get("timestep")) for r in rows] == times
    assert [r.get("file") for r in rows] == [f"run_{k:05d}_particles.vtp" for k in range(3)]
    for k, (t, a) in enumerate(zip(times, atoms)):
        data = read_xml(tmp_path / f"run_{k:05d}_particles.vtp")
        n = len(a["id"])
        assert data.GetNumberOfPoints() == n and data.GetNumberOfVerts() == n
        np.testing.assert_array_equal(vtk_to_numpy(data.GetPoints().GetData()), a["x"])
        ids = data.GetPointData().GetArray("id")
        assert ids.GetDataType() == vtk.VTK_LONG_LONG or ids.GetDataType() == vtk.VTK_LONG
        np.testing.assert_array_equal(vtk_to_numpy(ids), a["id"])
        np.testing.assert_array_equal(vtk_to_numpy(data.GetPointData().GetArray("radius")),
                                      a["radius"])
        np.testing.assert_array_equal(vtk_to_numpy(data.GetPointData().GetArray("v")), a["v"])
        assert vtk_to_numpy(data.GetFieldData().GetArray("TimeValue"))[0] == t
        mesh = read_xml(tmp_path / f"run_{k:05d}_meshes.vtp")
        assert mesh.GetNumberOfPolys() == len(tris)
        np.testing.assert_allclose(vtk_to_numpy(mesh.GetPoints().GetData()), verts, atol=1e-12)
    # pyvista's PVD reader: real times, not frame numbers.
    pv = pytest.importorskip("pyvista")
    reader = pv.get_reader(str(tmp_path / "run_particles.pvd"))
    np.testing.assert_allclose(reader.time_values, times, rtol=0, atol=0)
    reader.set_active_time_value(times[-1])
    last = reader.read()[0]
    np.testing.assert_array_equal(np.asarray(last["id"]), atoms[-1]["id"])
    assert np.asarray(last["id"]).dtype.kind == "i"


def test_empty_frame_is_a_valid_dataset(sim, tmp_path):
    mat = sim.add_material(Material(young=5e6, poisson=0.3, density=700.0, restitution=0.4,
                                    friction=0.5))
    tilted_floor(sim, mat)
    parts, meshes = sim.write_vtk(tmp_path / "empty")
    data = read_xml(parts)
    assert data.GetNumberOfPoints() == 0 and data.GetNumberOfVerts() == 0
    assert read_xml(meshes).GetNumberOfPolys() == 2
    parts_u, _ = sim.write_vtk(tmp_path / "empty", fmt="vtu")
    assert read_xml(parts_u).GetNumberOfPoints() == 0
    pv = pytest.importorskip("pyvista")
    assert pv.read(parts).n_points == 0


def test_meshio_reads_the_unstructured_grid_with_integer_ids(sim, tmp_path):
    meshio = pytest.importorskip("meshio")
    mat = sim.add_material(Material(young=5e6, poisson=0.3, density=700.0, restitution=0.4,
                                    friction=0.5))
    _, tris = tilted_floor(sim, mat)
    sim.insert_box((0.02, 0.02, 0.1), (0.18, 0.18, 0.3), [0.01], [1.0], mat, mass=0.02, seed=1)
    sim.step(10)
    parts, meshes = sim.write_vtk(tmp_path / "frame", fmt="vtu")
    a = sim.extract_atoms()
    m = meshio.read(parts)
    np.testing.assert_array_equal(m.points, a["x"])
    assert m.point_data["id"].dtype == np.int64
    np.testing.assert_array_equal(m.point_data["id"], a["id"])
    assert m.cells_dict["vertex"].shape == (len(a["id"]), 1)
    mm = meshio.read(meshes)
    assert mm.cells_dict["triangle"].shape == (len(tris), 3)


def test_bad_vtk_format_and_path_name_the_value(sim, tmp_path):
    with pytest.raises(ValueError, match="fmt = 'vtk'"):
        sim.write_vtk(tmp_path / "x", fmt="vtk")
    with pytest.raises(ValueError, match="VtkSeries fmt = 'xml'"):
        VtkSeries(tmp_path / "x", fmt="xml")


def test_abi_rejects_a_path_that_is_neither_vtp_nor_vtu(sim, tmp_path):
    from afrlift.dem import DemArgumentError
    from afrlift.dem._library import ffi, lib
    path = str(tmp_path / "frame_particles.vtk")
    with pytest.raises(DemArgumentError, match=r"frame_particles.vtk' must end in .vtp"):
        sim._call(lib.dem_write_vtk, path.encode(), ffi.NULL)
    assert not (tmp_path / "frame_particles.vtk").exists()
