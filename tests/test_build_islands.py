"""Islands: K copies of an RVE in one frame file, each its own RVE."""

import numpy as np
import pytest

from rvelab.builders.crystal import fcc_cube
from rvelab.builders.islands import islands
from rvelab.errors import SetupError


def test_copies_are_translates_with_their_own_tag_ranges():
    one = fcc_cube(2, 1.0)
    many = islands(one, 5, gap=2.5)
    n = one.natoms
    assert many.natoms == 5 * n
    assert [r.tag_range for r in many.frame.rves] == [(k * n + 1, (k + 1) * n) for k in range(5)]
    for k in range(5):
        block = many.positions[k * n : (k + 1) * n]
        shift = block - one.positions
        assert np.ptp(shift, axis=0).max() < 1e-12  # a rigid translate
        o = np.array(many.frame.rves[k].origin) - np.array(one.frame.rves[0].origin)
        np.testing.assert_allclose(o, shift[0], atol=1e-12)
    np.testing.assert_array_equal(many.frame.rve, (many.frame.tags - 1) // n)
    # blocks are at least gap apart
    lo = [many.positions[k * n : (k + 1) * n].min(axis=0) for k in range(5)]
    hi = [many.positions[k * n : (k + 1) * n].max(axis=0) for k in range(5)]
    for a in range(5):
        for b in range(a + 1, 5):
            sep = np.maximum(lo[b] - hi[a], lo[a] - hi[b]).max()
            assert sep >= 2.5 - 1e-12
    # links and facets stay inside their copy
    for tags in (many.frame.links, many.frame.facets):
        copy = (tags - 1) // n
        assert np.all(copy == copy[:, :1])
    np.testing.assert_array_equal(many.frame.facet_rve, (many.frame.facets[:, 0] - 1) // n)


def test_bad_input_is_refused():
    one = fcc_cube(1, 1.0)
    with pytest.raises(SetupError, match="count must be an integer >= 1, got 0"):
        islands(one, 0, 1.0)
    with pytest.raises(SetupError, match="gap must be > 0"):
        islands(one, 2, -1.0)
