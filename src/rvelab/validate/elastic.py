"""Reference 3: C11, C12, C44 from +-1e-4 strains, RVE under P vs periodic box vs published.

RVE: from the study's relaxed states at ``e11+-`` (F = I +- 1e-4 e1 (x) e1) and
``g12+-`` (symmetric shear, F12 = F21 = +-0.5e-4), divided by the change of the
frame surface's mean strain (so the penalty residual does not enter):
``C11 = d sigma11 / d eps11``, ``C12 = d sigma22 / d eps11``,
``C44 = d sigma12 / d gamma12`` with ``gamma12 = F12 + F21``. The RVE's
reference is prestressed by its free surfaces (sigma(I) ~ 1/n), so the raw
constants carry the same O(1/n) bias as reference 2; the Richardson value of
the two largest sizes removes its c/n part.

Periodic box: :class:`~rvelab.validate.periodic_box.PeriodicBox` at its
zero-pressure lattice constant, ``change_box`` strains of +-1e-4 (simple shear
for C44).
"""

import numpy as np

from rvelab.validate.convergence import richardson
from rvelab.validate.materials import EV_A3_GPA
from rvelab.validate.periodic_box import PeriodicBox
from rvelab.validate.report import Row, Table
from rvelab.validate.study import STRAIN

#: periodic box vs the published constants; extrapolated RVE vs the box (quick, full)
PUBLISHED_TOL = 1e-3
RVE_BIAS = 1.0  # raw RVE within RVE_BIAS / n of the box
EXTRAP_TOL = {True: 0.03, False: 0.01}
NAMES = ("C11", "C12", "C44")


def rve_constants(res):
    """(C11, C12, C44) in GPa of one :class:`~rvelab.validate.study.SizeResult`."""
    r = res.records
    de = r["e11+"].F_frame[0, 0] - r["e11-"].F_frame[0, 0]
    c11 = (r["e11+"].sigma[0, 0] - r["e11-"].sigma[0, 0]) / de
    c12 = (r["e11+"].sigma[1, 1] - r["e11-"].sigma[1, 1]) / de
    gp, gm = r["g12+"].F_frame, r["g12-"].F_frame
    dg = (gp[0, 1] + gp[1, 0]) - (gm[0, 1] + gm[1, 0])
    s12 = lambda s: 0.5 * (s[0, 1] + s[1, 0])  # noqa: E731
    c44 = (s12(r["g12+"].sigma) - s12(r["g12-"].sigma)) / dg
    return np.array([c11, c12, c44]) * EV_A3_GPA


def periodic_constants(material, a0):
    with PeriodicBox(material, a=a0) as box:
        return np.array(box.elastic_constants(STRAIN)) * EV_A3_GPA


def run(study, quick=True, kind="P", box=None):
    """Table of reference 3. ``box``: the periodic box's (C11, C12, C44) in GPa if already known."""
    import time

    t0 = time.perf_counter()
    m = study.material
    table = Table("elastic", f"3. Elastic constants of {m.name} from +-{STRAIN:g} strains: RVE under {kind}, "
                             "periodic box, published")
    box = periodic_constants(m, study.a0) if box is None else np.asarray(box)
    published = np.array([m.c11, m.c12, m.c44])
    for name, b, p in zip(NAMES, box, published):
        table.add(Row.compare(f"{name}: LAMMPS periodic box vs published", b, p, PUBLISHED_TOL, "GPa"))
    sizes = []
    for n in study.sizes(kind):
        bad = study.get(kind, n).unconverged(["I", "e11+", "e11-", "g12+", "g12-"])
        if bad:
            table.add(Row(f"RVE {kind} n={n} relaxation", float("nan"), float("nan"), float("inf"), 0.0, False,
                          "", f"minimization stopped above ftol at {', '.join(bad)}: not compared"))
        else:
            sizes.append(n)
    consts = {n: rve_constants(study.get(kind, n)) for n in sizes}
    for n in sizes:
        for name, c, b in zip(NAMES, consts[n], box):
            table.add(Row.compare(f"{name}: RVE {kind} n={n} vs periodic box", c, b, RVE_BIAS / n, "GPa",
                                  "size bias below 1/n"))
    if len(sizes) >= 2:
        n1, n2 = sizes[-2], sizes[-1]
        ext = richardson(n1, consts[n1], n2, consts[n2])
        for name, c, b in zip(NAMES, ext, box):
            table.add(Row.compare(f"{name}: RVE {kind} Richardson ({n1}, {n2}) vs periodic box", c, b,
                                  EXTRAP_TOL[quick], "GPa"))
    table.wall = time.perf_counter() - t0
    return table, {"box": box, "rve": consts}
