"""Interactions counted once (rvelab.builders.counted_once): the shared-boundary bias removed
in the force computation itself, not in post-processing.

Nearest-neighbour Morse bonds on the fcc lattice make the stress a bond count
(rvelab.validate.shared_boundary): the closed cube holds 1 + 1/(2n) times the
periodic cell's bonds, all the surplus lying in the faces. With the + copies'
in-face pairs excluded and the constraint exact, D and P give Cauchy-Born's
stress; without the exclusion exactly the 1/(2n) surplus comes back.
"""

import numpy as np
import pytest

from rvelab.build import fcc_cube
from rvelab.builders.counted_once import copy_groups, exclusion_commands
from rvelab.errors import SetupError
from rvelab.validate.crystal_rve import CrystalRVE
from rvelab.validate.materials import AL_MORSE_NN
from rvelab.validate.references import cauchy_born_stress
from rvelab.validate.study import LOAD_CASES


@pytest.mark.parametrize("kind", ["D", "P"])
@pytest.mark.parametrize("n", [3, 4])
def test_nearest_neighbour_crystal_gives_cauchy_born_with_the_rule_and_the_surplus_without(kind, n):
    for counted_once, factor in ((True, 1.0), (False, 1.0 + 0.5 / n)):
        with CrystalRVE(n, kind, material=AL_MORSE_NN, enforce="exact", counted_once=counted_once) as rve:
            rve.relax(np.eye(3))
            for case in ("uniaxial 1%", "shear 5%"):
                rec = rve.relax(LOAD_CASES[case])
                ref = cauchy_born_stress(AL_MORSE_NN, rec.F_frame)
                assert np.abs(rec.sigma - factor * ref).max() < 1e-8 * np.abs(ref).max()


def test_the_copies_of_a_cube_are_its_plus_faces():
    """Per axis the + copies are the atoms of the + face: (2n + 1)^2 / 2 rounded up on fcc faces."""
    n = 3
    rve = fcc_cube(n, 1.0)
    groups = copy_groups(rve.positions, rve.frame.links, rve.cell, 3)
    hi = rve.positions.max(axis=0)
    for a in range(3):
        on_face = np.nonzero(np.isclose(rve.positions[:, a], hi[a]))[0] + 1
        assert groups[a + 1] == sorted(on_face.tolist())
        assert len(on_face) == 2 * n * n + 2 * n + 1  # fcc (100) face of n cells, corners included
    lines = exclusion_commands(groups)
    assert lines[-1] == ("neigh_modify exclude group rvelab_copies_1 rvelab_copies_1 exclude group "
                         "rvelab_copies_2 rvelab_copies_2 exclude group rvelab_copies_3 rvelab_copies_3")


def test_a_link_that_is_no_cell_translate_is_refused():
    rve = fcc_cube(2, 1.0)
    links = np.array(rve.frame.links)
    links[0, 1] = links[1, 1] if links[1, 0] != links[0, 0] else links[-1, 1]
    with pytest.raises(SetupError, match="is not a translate by a sum of distinct cell vectors"):
        copy_groups(rve.positions, links, rve.cell, 3)
