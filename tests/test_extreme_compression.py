"""Compression of a Cu crystal RVE to J = det F = 0.7 (about -120 GPa) in steps of 0.05.

F = J^(1/3) I, each step remapped from the previous relaxed state and
minimised. D and P: no atom lost, converged, hydrostatic and monotonic stress,
|v| = J |V| exactly, and the stress change from the reference within 1/n of
Cauchy-Born (ASE, periodic cell) at every J. S holds only the area-weighted
mean of the frame; under strong compression the frame of this small crystal
folds (corners in, faces out) and the stress collapses. The pass criterion for
S is that this never happens silently: whenever its stress leaves D's by more
than 20 %, the frame volume (output column 19) has left J |V| by more than 2 %.
"""

import numpy as np
import pytest

from rvelab.validate.crystal_rve import CrystalRVE
from rvelab.validate.materials import CU_MISHIN
from rvelab.validate.references import cauchy_born_stress

N = 3
JS = np.round(np.arange(0.95, 0.699, -0.05), 2)


def path(kind):
    with CrystalRVE(N, kind, ftol=1e-6) as rve:
        ref = rve.relax(np.eye(3))
        rows = []
        for j in JS:
            rec = rve.relax(j ** (1 / 3) * np.eye(3), from_reference=False)
            assert rve.lmp.get_natoms() == rve.natoms
            rows.append((j, rec, rec.sigma - ref.sigma))
        return rve.rve.volume, rows


@pytest.mark.parametrize("kind", ["D", "P"])
def test_compression_to_J_0_7(kind):
    volume, rows = path(kind)
    last = 0.0
    for j, rec, ds in rows:
        s = rec.sigma
        assert np.all(np.isfinite(s))
        p = np.trace(s) / 3
        assert np.abs(s - p * np.eye(3)).max() <= 1e-3 * np.abs(s).max()  # hydrostatic (ftol 1e-6)
        assert ds[0, 0] < last  # more compressive at every step
        last = ds[0, 0]
        assert rec.volume == pytest.approx(j * volume, rel=1e-12)
        cb = cauchy_born_stress(CU_MISHIN, j ** (1 / 3) * np.eye(3))[0, 0]
        assert abs(ds[0, 0] - cb) < abs(cb) / N, f"J = {j}"
    assert rows[-1][2][0, 0] < -0.7  # eV/Å^3 (-112 GPa): the compression really went that far


def test_traction_frame_folding_under_compression_is_visible():
    volume, rows_s = path("S")
    _, rows_d = path("D")
    departed = 0
    for (j, rs, ds_s), (_, rd, ds_d) in zip(rows_s, rows_d):
        assert np.all(np.isfinite(rs.sigma))
        volume_error = abs(rs.volume / (j * volume) - 1)
        if abs(ds_s[0, 0] - ds_d[0, 0]) > 0.2 * abs(ds_d[0, 0]):
            departed += 1
            assert volume_error > 0.02, f"J = {j}: S left D silently"
        else:
            assert volume_error < 0.01
    assert rows_s[0][2][0, 0] < 0  # S compresses at first ...
    assert departed > 0  # ... and this small crystal does fold under S before J = 0.7
