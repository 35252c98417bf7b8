import pytest

from afrlift.dem import Material, Simulation


@pytest.fixture
def wood():
    return Material(young=5e6, poisson=0.3, density=700.0, restitution=0.4, friction=0.5)


@pytest.fixture
def box_sim(wood):
    sim = Simulation(dt=1e-5, domain=((0, 0, 0), (0.2, 0.2, 0.4)))
    t = sim.add_material(wood)
    for k in range(3):
        n = [0.0, 0.0, 0.0]
        n[k] = 1.0
        sim.add_plane((0, 0, 0), n, t)
        if k < 2:
            sim.add_plane((0.2, 0.2, 0.2), [-c for c in n], t)
    yield sim, t
    sim.close()
