"""The tangential history of a pair contact across neighbour builds that swap its owner.

Of two equal spheres the pair list's owner is the one first in cell order, so a sphere rolling
down the side of another changes owner at the build after it passes into the lower one's layer
of cells; the history, kept as seen from the owner, must then be negated, exactly.
"""
import numpy as np

from afrlift.dem import Material, Simulation

R = 0.005


def roll_down(skin: float) -> tuple[np.ndarray, float]:
    """Sphere A, set on top of sphere B just off its -x side, rolls down B onto the floor."""
    mat = Material(young=5e6, poisson=0.3, density=1000.0, restitution=0.5, friction=0.5)
    with Simulation(dt=1e-5, domain=((0, 0, 0), (0.1, 0.1, 0.1)), threads=1, skin=skin) as sim:
        t = sim.add_material(mat)
        sim.add_plane((0, 0, 0), (0, 0, 1), t)
        sim.add_particles([[0.05, 0.05, R], [0.05 - 0.0035, 0.05, 3 * R]], R, t)
        states = []
        for _ in range(20):
            sim.step(500)
            a = sim.extract_atoms()
            order = np.argsort(a["id"])
            states.append(np.concatenate([a["x"][order], a["v"][order], a["omega"][order]]))
        return np.array(states), sim.extract_variable("neighbor_builds")


def test_history_survives_a_change_of_owner_bit_for_bit():
    # skin 2.5 mm: cells of 12.5 mm, B (z 5 mm) in the bottom layer, A (z 15 mm) in the one
    # above until, still touching B (centres 10 mm apart), it passes z 12.5 mm at about 42
    # degrees from the top, and a build makes it the owner. Skin 30 mm: cells of 50 mm, both
    # spheres in the bottom layer, A (lower x) the owner throughout, one build.
    swapped, builds = roll_down(0.0025)
    kept, one_build = roll_down(0.03)
    assert builds > 5 and one_build == 1
    a_z = swapped[:, 1, 2]
    distance = np.linalg.norm(swapped[:, 1] - swapped[:, 0], axis=1)
    assert np.any((a_z < 0.0125) & (distance < 2 * R))  # touching in B's layer of cells
    assert distance[-1] > 2 * R and a_z[-1] < 2 * R  # A rolled off, down beside B
    # The same contact seen from either sphere is exactly the negated one, so the two runs
    # agree bit for bit; a history carried with the wrong sign moves A's spin by 6e-4.
    np.testing.assert_array_equal(swapped, kept)
