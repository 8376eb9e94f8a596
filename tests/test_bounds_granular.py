"""Bound character of the constraints (thesis §5): a frictional 3D packing under D, P and S.

The packing from rvelab.builders.granular is compressed and then sheared in
quasi-static steps (damped MD until the kinetic energy is negligible). At every
load step |sigma_11| is ordered D >= P >= S, and so is |sigma_12| at every
shear step. During the compression steps sigma_12 is only the fluctuation of a
small packing (a few per cent of sigma_11) and has no order to keep.

The packing is built at zero pressure below jamming (packing fraction 0.60):
under D and P the frame is held kinematically, so compression jams it and it
carries load. Under S only the area-weighted mean of the frame positions is
prescribed; the loose frame is not held and the packing carries almost no
stress, so P >= S holds with S near zero here (doc/fix_rve_traction.rst).
"""

import numpy as np
import pytest

import rvelab
from rvelab.builders.granular import granular_rve, periodic_packing
from rvelab.outputs import fix_vector

STYLES = {"D": "rve/linear", "P": "rve/periodic", "S": "rve/traction"}


def load_path():
    steps = [np.diag([1 - 0.02 * k, 1, 1]) for k in range(1, 4)]
    for k in range(1, 4):
        f = np.diag([0.94, 1.0, 1.0])
        f[0, 1] = 0.02 * k
        steps.append(f)
    return steps


@pytest.fixture(scope="module")
def packing_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("packing")
    granular_rve(periodic_packing(100, (0.8, 1.2), 0.60, dimension=3, seed=7)).write(out)
    return out


def quasi_static_path(out, kind, tol=1e-8, cap=10000):
    lmp = rvelab.lammps_instance()
    lmp.commands_string(f"""
        units lj
        atom_style sphere
        atom_modify map array
        boundary s s s
        comm_modify vel yes
        read_data {out / 'rve.data'}
        pair_style granular
        pair_coeff * * hertz/material 1e4 0.3 0.3 tangential mindlin NULL 1.0 0.5 damping tsuji
        neighbor 0.2 bin
        timestep 2e-3
        fix C all {STYLES[kind]} frame {out / 'rve.frame'}
        fix I all nve/sphere
        fix V all viscous 2.0
        compute ke all ke
        run 0 post no
    """)
    rows = []
    for f in load_path():
        lmp.command("fix_modify C F " + " ".join(repr(float(v)) for v in f.ravel()))
        for _ in range(cap // 250):
            lmp.command("run 250 post no")
            if lmp.extract_compute("ke", 0, 0) < tol:
                break
        out_row = fix_vector(lmp, "C")
        rows.append((out_row[0], 0.5 * (out_row[1] + out_row[3])))
    lmp.close()
    return np.abs(np.array(rows))


def test_D_bounds_P_bounds_S_at_every_load_step(packing_dir):
    s = {kind: quasi_static_path(packing_dir, kind) for kind in STYLES}
    # a loaded packing, not a trivial zero: D and P carry the compression
    assert s["D"][-1, 0] > 10 and s["P"][-1, 0] > 5
    for step, f in enumerate(load_path()):
        sheared = f[0, 1] != 0.0
        for comp in (0, 1) if sheared else (0,):  # |sigma_11|, |sigma_12|
            d, p, t = s["D"][step, comp], s["P"][step, comp], s["S"][step, comp]
            assert d >= p >= t, (step, comp, d, p, t)
        if not sheared:
            assert max(s[k][step, 1] for k in s) < 0.05 * s["D"][step, 0]
    # the gap D - P is real: the periodic frame relaxes what the linear frame forbids
    assert s["D"][-1, 0] > 1.2 * s["P"][-1, 0]
