"""Simple shear of a Cu crystal RVE to F12 = 1.0 in 20 steps under D, P and S.

Each step remaps the relaxed state by the shear increment and minimises again
(the crystal slips on the way). Pass: no atom is lost, every state converges
with finite, bounded stress and a held constraint; the stress stays symmetric
(static equilibrium with central forces has no net moment, so sum a_q (x) x_q
is symmetric); and the response is objective: turning the final state rigidly
by R^T of F = R U gives exactly R^T sigma R, the stress at U.
"""

import numpy as np
import pytest

from rvelab.validate.crystal_rve import CrystalRVE
from rvelab.validate.materials import EV_A3_GPA

STEPS = 20
RESIDUAL = {"D": 1e-2, "P": 1e-2, "S": 1e-3}  # Å for D and P, dimensionless ||G||/|V| for S


def polar(f):
    u, s, vt = np.linalg.svd(f)
    return u @ vt


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_simple_shear_to_one(kind):
    with CrystalRVE(3, kind, ftol=1e-6) as rve:
        natoms = rve.natoms
        rve.relax(np.eye(3))
        history = []
        for gamma in np.linspace(0.0, 1.0, STEPS + 1)[1:]:
            f = np.eye(3)
            f[0, 1] = gamma
            rec = rve.relax(f, from_reference=False)  # strict: every step converges
            assert rve.lmp.get_natoms() == natoms
            s = rec.sigma
            assert np.all(np.isfinite(s)) and np.abs(s).max() * EV_A3_GPA < 500.0
            assert np.abs(s - s.T).max() <= 1e-4 * np.abs(s).max()
            assert rec.residual < RESIDUAL[kind]
            history.append(s[0, 1])
        # the crystal yielded on the way: the shear stress is not monotonic
        assert np.max(history) > 1.5 * history[-1]
        # objectivity at F = R U: turn the final state by R^T (a remap of all atoms), then sigma(U) = R^T sigma R
        r = polar(f)
        sigma_f = rec.sigma
        rve.lmp.command("fix_modify C F " + " ".join(repr(float(v)) for v in (r.T @ f).ravel()))
        rve.lmp.command("run 0 post no")
        from rvelab.library import rve_outputs

        sigma_u = rve_outputs(rve.lmp, "C").sigma
        assert np.abs(sigma_u - r.T @ sigma_f @ r).max() <= 1e-9 * np.abs(sigma_f).max()
        assert np.abs(sigma_u - sigma_u.T).max() <= 1e-4 * np.abs(sigma_u).max()
        if kind == "S":  # the free frame: its enclosed volume departs from det F |V| = |V| but stays positive
            vol = rve_outputs(rve.lmp, "C").volume
            assert 0.5 * rve.rve.volume < vol < 1.5 * rve.rve.volume
