"""A new F between runs that skip their setup (``run N pre no``), as the FE² farm runs its RVEs.

The rve fixes apply a constant F set between two runs at the first step of
the second one when it has no setup: the atoms are mapped affinely as in a
setup, and the neighbour lists are rebuilt if the map moved them too far.
Checked against a run with setup: the mapped positions, and the forces of
that step against forces from fresh neighbour lists at the same positions
(a missed rebuild would lose or keep whole contacts).
"""

from pathlib import Path

import numpy as np
import pytest

from rvelab.scene import load_scene

SCENES = Path(__file__).resolve().parents[1] / "inputs" / "scenes"


@pytest.fixture(scope="module")
def relaxed(tmp_path_factory):
    """The patch scene's RVE relaxed at F = 1: what a farm needs, and its restart file."""
    from rvelab.fe2.comm import SerialComm
    from rvelab.fe2.farm import RVEFarm
    from rvelab.fe2.solver import micro_settings
    from rvelab.scene_rve import build_rve

    work = tmp_path_factory.mktemp("relaxed")
    scene = load_scene(SCENES / "fe2-patch.toml")
    rve = build_rve(scene)
    micro = micro_settings(scene, float(np.mean(rve.radii)))
    farm = RVEFarm(rve, 1, micro, work, SerialComm(), 1, prefix="relaxed")
    try:
        farm.set_F(np.eye(3)[None])
        farm.relax()
        blobs = farm.restart_blobs()
    finally:
        farm.close()
    return rve, micro, blobs


def farm_at_rest(relaxed, work, prefix, neigh_modify=None):
    """A farm continuing the relaxed RVE, set up once (so a later run may skip its setup), at rest."""
    from rvelab.fe2.comm import SerialComm
    from rvelab.fe2.farm import RVEFarm

    rve, micro, blobs = relaxed
    farm = RVEFarm(rve, 1, micro, work, SerialComm(), 1, restart=blobs, prefix=prefix)
    if neigh_modify:
        farm.instances[0].command(f"neigh_modify {neigh_modify}")
    lmp = farm.instances[0].lmp
    n = lmp.extract_setting("nlocal")
    for name in ("v", "omega"):  # at rest, so one step moves nothing but the map
        lmp.numpy.extract_atom(name)[:n] = 0.0
    farm.instances[0].run(0)
    return farm


def state(farm):
    lmp = farm.instances[0].lmp
    n = lmp.extract_setting("nlocal")
    order = np.argsort(np.asarray(lmp.numpy.extract_atom("id"))[:n])
    x = np.asarray(lmp.numpy.extract_atom("x"))[:n][order, :2].copy()
    f = np.asarray(lmp.numpy.extract_atom("f"))[:n][order, :2].copy()
    return x, f


@pytest.mark.parametrize("strain, neigh_modify", [
    (1e-4, None),  # a ramp's small step: the lists stay valid
    (0.2, None),  # moves atoms far beyond half the skin: new contacts; LAMMPS's distance check rebuilds
    (0.2, "every 1 delay 5 check yes"),  # no check at this step: the fix asks for the rebuild
])
def test_new_F_in_a_continued_run_maps_atoms_and_rebuilds_lists_as_a_setup_does(relaxed, tmp_path, strain,
                                                                                neigh_modify):
    F = np.eye(3)
    F[0, 0], F[0, 1], F[1, 1] = 1 - strain, 0.5 * strain, 1 + 0.3 * strain

    setup = farm_at_rest(relaxed, tmp_path, "setup", neigh_modify)
    x0, _ = state(setup)
    setup.set_F(F[None])
    setup.instances[0].run(0)  # with setup: the map, then the forces
    x_setup, _ = state(setup)
    setup.close()

    cont = farm_at_rest(relaxed, tmp_path, "continued", neigh_modify)
    assert np.array_equal(state(cont)[0], x0)  # the same state to start from
    cont.set_F(F[None])
    cont.instances[0].run(1, pre=False)  # no setup: the fix maps the atoms after the step's update
    x_cont, f_cont = state(cont)
    cont.instances[0].run(0)  # setup at the same positions: forces from fresh lists
    _, f_fresh = state(cont)
    cont.close()

    moved = np.abs(x_setup - x0).max()
    assert moved > 0.5 * strain  # the map did move the atoms (RVE size ~ 10)
    # one step of a system at rest adds dt^2 f / 2m to the map: far below the map itself
    assert np.abs(x_cont - x_setup).max() <= 1e-3 * moved
    assert np.abs(f_cont - f_fresh).max() <= 1e-9 * np.abs(f_fresh).max()
