"""Forces and torques of rve/periodic and rve/traction are minus the derivatives of their energy."""

import numpy as np
import pytest

from cloud import F_GENERAL, create, energy, fd_forces, fd_torques

FIXES = {
    "P": "rve/periodic frame {frame} F {F} penalty 3.7 2.3 remap no",
    "S": "rve/traction frame {frame} F {F} penalty 0.9 remap no",
}


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kind", ["P", "S"])
def test_forces_are_minus_energy_gradient(lmp, tmp_path, kind, dim):
    n, _ = create(lmp, tmp_path, dim, FIXES[kind])
    force = lmp.numpy.extract_atom("f")[:n].copy()
    assert np.abs(force[:, :dim]).max() > 0.1
    fd = fd_forces(lmp, n, dim)
    assert np.abs(fd - force).max() / np.abs(force).max() < 1e-6
    if dim == 2:
        assert np.all(force[:, 2] == 0.0)


@pytest.mark.parametrize("dim", [2, 3])
def test_periodic_torques_are_minus_energy_gradient(lmp, tmp_path, dim):
    n, _ = create(lmp, tmp_path, dim, FIXES["P"])
    torque = lmp.numpy.extract_atom("torque")[:n].copy()
    assert np.abs(torque).max() > 0.1
    fd = fd_torques(lmp, n, dim)
    assert np.abs(fd - torque).max() / np.abs(torque).max() < 1e-6
    # couples are anti-periodic: linked pairs' torques cancel in sum
    np.testing.assert_allclose(torque.sum(axis=0), 0.0, atol=1e-12 * np.abs(torque).max())
    if dim == 2:
        assert np.abs(torque[:, :2]).max() == 0.0


def test_traction_has_no_torques(lmp, tmp_path):
    n, _ = create(lmp, tmp_path, 3, FIXES["S"])
    assert np.abs(lmp.numpy.extract_atom("torque")[:n]).max() == 0.0


@pytest.mark.parametrize("kind", ["P", "S"])
def test_energy_is_the_documented_penalty(lmp, tmp_path, kind):
    """Without centroid spring and rotations the energy is eps/2 sum |r|^2 (P) or eps/2 |G|^2 (S)."""
    extra = " centroid no" + (" rotate free" if kind == "P" else "")
    n, frame = create(lmp, tmp_path, 3, FIXES[kind] + extra)
    x = lmp.numpy.extract_atom("x")[:n].copy()
    x0 = frame_reference(lmp, n)
    o = np.array(frame.rves[0].origin)
    if kind == "P":
        r = [x[b - 1] - x[a - 1] - F_GENERAL @ (x0[b - 1] - x0[a - 1]) for a, b in frame.links]
        expected = 0.5 * 3.7 * np.sum(np.square(r))
    else:
        g = (x - o).T @ frame.area - frame.rves[0].volume * F_GENERAL
        expected = 0.5 * 0.9 * np.sum(g * g)
    assert energy(lmp) == pytest.approx(expected, rel=1e-12)


def frame_reference(lmp, n):
    """Reference positions X from the fix's per-atom state (columns 1-3)."""
    state = lmp.numpy.extract_fix("C", 1, 2)
    return np.array(state[:n, :3])
