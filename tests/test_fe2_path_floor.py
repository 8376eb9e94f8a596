"""The quasi-static path floor of an FE² load step (rvelab.fe2.path_floor): its cap and its sum."""

import numpy as np
import pytest

from rvelab.fe2.path_floor import INERTIAL_NUMBER, path_cap, rve_path_floor


def test_the_cap_without_a_strain_rate_is_an_inertial_number_of_1e_3():
    """I = gamma_dot d sqrt(rho / p) with gamma_dot = cap / dt gives back 10^-3."""
    dt, d, rho, p = 0.02, 105.85, 100.0, 1e5
    cap = path_cap(0.0, dt, d, rho, p)
    assert cap.cap / dt * d * np.sqrt(rho / p) == pytest.approx(INERTIAL_NUMBER, rel=1e-12)
    assert "inertial number" in cap.source and "mean pressure 100000" in cap.source
    # four times the pressure: twice the rate (sqrt(p)), half the diameter: twice again
    assert path_cap(0.0, dt, d / 2, rho, 4 * p).cap == pytest.approx(4 * cap.cap, rel=1e-12)


def test_a_strain_rate_is_the_cap_and_a_reference_without_pressure_gives_none():
    assert path_cap(3e-6, 0.02, 1.0, 1.0, 0.0) == path_cap(3e-6, 0.02, 1.0, 1.0, 5.0)
    assert path_cap(3e-6, 0.02, 1.0, 1.0, 0.0).cap == 3e-6
    none = path_cap(0.0, 0.02, 1.0, 1.0, 0.0)
    assert np.isnan(none.cap) and "mean pressure is 0" in none.source


def test_every_rve_counts_its_own_largest_change_of_F():
    F0 = np.tile(np.eye(3), (3, 1, 1))
    F1 = F0.copy()
    F1[0, 0, 1] = 2e-4  # shear
    F1[1, 1, 1] = 1 - 6e-4  # compression: the largest |dF_ij| counts, whatever its sign
    floor = rve_path_floor(F0, F1, 1e-5)
    np.testing.assert_allclose(floor, [20.0, 60.0, 0.0], rtol=1e-12)  # the third RVE does not move: free
