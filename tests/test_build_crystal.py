"""The fcc cube builder: counts of the thesis (10.1.1) and a frame of surface atoms."""

import numpy as np
import pytest

from rvelab.build import fcc_cube
from rvelab.errors import SetupError


def test_fcc_cube_counts_of_the_thesis():
    rve = fcc_cube(10, 3.615)
    assert len(rve.positions) == 4631
    assert len(rve.frame.tags) == 1202


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_fcc_cube_frame_is_the_surface(n):
    a = 2.0
    rve = fcc_cube(n, a)
    x = rve.positions
    assert len(x) == (n + 1) ** 3 + 3 * n * n * (n + 1)
    on_face = np.any(np.isclose(x, 0.0) | np.isclose(x, n * a), axis=1)
    np.testing.assert_array_equal(rve.frame.tags, np.nonzero(on_face)[0] + 1)
    assert rve.frame.rves[0].volume == pytest.approx((n * a) ** 3)
    # nearest-neighbour distance a / sqrt(2): a perfect fcc lattice
    d = np.linalg.norm(x[:, None] - x[None], axis=-1)
    np.fill_diagonal(d, np.inf)
    np.testing.assert_allclose(d.min(axis=1), a / np.sqrt(2), rtol=1e-12)


def test_fcc_cube_rejects_bad_size():
    with pytest.raises(SetupError, match=r"n must be an integer >= 1, got 0"):
        fcc_cube(0, 1.0)
