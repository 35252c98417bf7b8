"""Calls on one simulation from several threads are serialised; close() waits for a running
step instead of freeing the core under it."""
import threading

import numpy as np

from afrlift.dem import Material, Simulation
from afrlift.dem._library import ffi, lib


def _bed(n_side=8):
    sim = Simulation(dt=2e-5, domain=((0, 0, 0), (0.2, 0.2, 0.4)))
    t = sim.add_material(Material(young=5e6, poisson=0.3, density=700.0))
    sim.add_plane((0, 0, 0), (0, 0, 1), t)
    g = (np.arange(n_side) + 0.5) * 0.2 / n_side
    x = np.array([[a, b, c] for a in g for b in g for c in g[:4] + 0.05])
    sim.add_particles(x, 0.008, t)
    return sim, t


def _run_in_thread(fn):
    errors = []

    def body():
        try:
            fn()
        except BaseException as e:  # reported to the test thread
            errors.append(e)

    th = threading.Thread(target=body)
    th.start()
    return th, errors


def _wait_until_inside(sim, th):
    """Until the worker thread holds the simulation's lock (is inside a call)."""
    while th.is_alive():
        if not sim._lock.acquire(blocking=False):
            return True
        sim._lock.release()
    return False


def test_close_during_a_step_waits_for_the_step():
    sim, _ = _bed()
    th, errors = _run_in_thread(lambda: sim.step(3000))
    _wait_until_inside(sim, th)
    sim.close()  # blocks until the step has returned, then frees the core
    th.join()
    assert errors == []
    assert sim._h is None


def test_particles_added_during_a_step_are_all_kept():
    sim, t = _bed()
    n0 = sim.get_natoms()
    th, errors = _run_in_thread(lambda: sim.step(2000))
    _wait_until_inside(sim, th)
    ids = sim.add_particles([[0.1, 0.1, 0.35], [0.05, 0.05, 0.35]], 0.008, t)
    th.join()
    assert errors == []
    sim.step(10)
    atoms = sim.extract_atoms()
    assert sim.get_natoms() == n0 + 2
    assert set(ids) <= set(atoms["id"].tolist())
    assert np.all(np.isfinite(atoms["x"]))
    sim.close()


def test_core_refuses_overlapping_calls_and_destroy_of_a_busy_handle():
    sim, _ = _bed()
    h = sim._h  # the raw handle, driven without the bridge's lock
    status = []
    th = threading.Thread(target=lambda: status.append(lib.dem_step(h, 4000)))
    th.start()
    refused = None
    n = ffi.new("int64_t *")
    while th.is_alive() and refused is None:
        if lib.dem_get_natoms(h, n) == lib.DEM_ERR_STATE:
            refused = ffi.string(lib.dem_last_error(h)).decode()
    destroy_status = lib.dem_destroy(h) if th.is_alive() else None
    destroy_message = ffi.string(lib.dem_last_error(ffi.NULL)).decode()
    th.join()
    assert status == [lib.DEM_OK]
    assert refused is not None and "in use by another call" in refused
    if destroy_status is not None:  # the step was still running when destroy was called
        assert destroy_status == lib.DEM_ERR_STATE
        assert "in use" in destroy_message
    assert lib.dem_get_natoms(h, n) == lib.DEM_OK  # the handle is intact
    sim.close()
