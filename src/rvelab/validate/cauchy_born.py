"""Reference 2: the homogenized stress of a perfect fcc RVE against Cauchy-Born.

For each constraint, load case and size the rvelab value is the change of the
homogenized stress from the relaxed reference state, ``sigma(F) - sigma(I)``;
the reference is ASE's stress of the perfect periodic cell,
``sigma_CB(F_f) - sigma_CB(F_f,I)``, at the mean deformation of the frame
surface ``F_f = (1/|V|) sum_q (x_q - O) (x) A_q`` (which differs from the
prescribed F by the penalty residual only, < 1e-4). The error is the largest
component difference over the largest reference component.

Reference state and free surfaces: the RVE's X is the perfect lattice, not a
relaxed cluster. Its free surfaces are stressed at F = I (the frame holds the
surface stress: sigma(I) > 0, ~ 1/n); subtracting sigma(I) removes that
prestress, and what remains is the O(1/n) size bias of the response
(``rvelab.validate.shared_boundary`` explains its bond-counting part).

Remedy (post-processing): with sizes n1 < n2 of one constraint,
``sigma_R = (n2 s(n2) - n1 s(n1)) / (n2 - n1)`` applied to ``s = sigma(F) - sigma(I)``
removes the c/n term of ``s(n) = s_inf + c/n + O(1/n^2)`` (Richardson
extrapolation in 1/n, :func:`rvelab.validate.convergence.richardson`). It is
reported for the two largest sizes.

An RVE whose atoms rearrange (atoms farther than :data:`~rvelab.validate.crystal_rve.SLIP`
from the affine image of the relaxed reference; under S the free edges and
corners of the small cubes do in shear) has left the elastic branch
Cauchy-Born describes: such sizes are listed in the row's note and left out
of the comparison, the order and the extrapolation.
"""

import numpy as np

from rvelab.validate.convergence import observed_order, richardson
from rvelab.validate.materials import EV_A3_GPA
from rvelab.validate.references import cauchy_born_stress
from rvelab.validate.report import Row, Table
from rvelab.validate.study import LOAD_CASES

#: tolerances: the raw size bias must stay below BIAS/n (D, P) or S_BIAS (S, no clear order);
#: the observed order of D and P within ORDER_TOL of 1; the extrapolated stress within EXTRAP_TOL
BIAS = 1.0
S_BIAS = 0.05
ORDER_TOL = 0.3
EXTRAP_TOL = {True: 0.03, False: 0.01}


def stress_change(res, case):
    return res.records[case].sigma - res.records["I"].sigma


def reference_change(material, a0, res, case):
    r, r0 = res.records[case], res.records["I"]
    return cauchy_born_stress(material, r.F_frame, a0) - cauchy_born_stress(material, r0.F_frame, a0)


def relative_error(value, reference):
    return float(np.abs(value - reference).max() / np.abs(reference).max())


def errors(study):
    """``{(kind, case): [(n, error, slipped, ds, ref), ...]}`` over the sizes of the study."""
    out = {}
    for kind in study.results:
        for case in LOAD_CASES:
            rows = []
            for n in study.sizes(kind):
                res = study.get(kind, n)
                ds = stress_change(res, case)
                ref = reference_change(study.material, study.a0, res, case)
                ok = not res.unconverged(["I", case])
                rows.append((n, relative_error(ds, ref) if ok else float("inf"), res.records[case].slipped(), ds, ref))
            out[(kind, case)] = rows
    return out


def run(study, quick=True):
    """Table of reference 2 from a :class:`~rvelab.validate.study.CrystalStudy`."""
    table = Table("cauchy_born", "2. Cauchy-Born: sigma(F) - sigma(I) of a perfect fcc Cu RVE vs the periodic cell")
    errs = errors(study)
    for (kind, case), all_rows in errs.items():
        label = f"{kind} {case}"
        for r in all_rows:
            if not np.isfinite(r[1]):
                table.add(Row(f"{label}: n={r[0]} relaxation", float("nan"), float("nan"), float("inf"), 0.0,
                              False, "", "minimization stopped above ftol: not compared"))
        # the sizes that converged and stayed on the elastic branch
        rows = [r for r in all_rows if not r[2] and np.isfinite(r[1])]
        bad = ", ".join(f"n={r[0]}: {r[2]}" for r in all_rows if r[2])
        note = f"rearranged atoms {bad}: those sizes not compared" if bad else ""
        if not rows:
            n, e, _, ds, ref = all_rows[-1]
            comp = np.unravel_index(np.abs(ref).argmax(), ref.shape)
            table.add(Row.info(f"{label}: n={n}, sigma_{comp[0] + 1}{comp[1] + 1} (rearranged at every size)",
                               ds[comp] * EV_A3_GPA, ref[comp] * EV_A3_GPA, "GPa", note))
            continue
        ns = [r[0] for r in rows]
        n, e, _, ds, ref = rows[-1]
        comp = np.unravel_index(np.abs(ref).argmax(), ref.shape)
        tol = BIAS / n if kind != "S" else S_BIAS
        table.add(Row(f"{label}: n={n}, sigma_{comp[0] + 1}{comp[1] + 1}", ds[comp] * EV_A3_GPA,
                      ref[comp] * EV_A3_GPA, e, tol, e <= tol, "GPa",
                      "; ".join(x for x in (f"size bias, error x n = {e * n:.3f}", note) if x)))
        if len(rows) < 2:
            continue
        p = observed_order(ns, [r[1] for r in rows])
        q = f"{label}: observed order in 1/n ({', '.join(map(str, ns))})"
        if kind == "S":
            table.add(Row.info(q, p, 1.0))
        else:
            table.add(Row(q, p, 1.0, abs(p - 1.0), ORDER_TOL, bool(abs(p - 1.0) <= ORDER_TOL)))
        (n1, _, _, d1, r1), (n2, _, _, d2, r2) = rows[-2], rows[-1]
        ext = richardson(n1, d1, n2, d2)
        ref_ext = 0.5 * (r1 + r2)
        e_ext = relative_error(ext, ref_ext)
        q = f"{label}: Richardson ({n1}, {n2})"
        if kind == "S":
            table.add(Row.info(q, ext[comp] * EV_A3_GPA, ref_ext[comp] * EV_A3_GPA, "GPa"))
        else:
            tol = EXTRAP_TOL[quick]
            table.add(Row(q, ext[comp] * EV_A3_GPA, ref_ext[comp] * EV_A3_GPA, e_ext, tol, e_ext <= tol, "GPa"))
    # the error-against-size grid
    sizes = sorted({r[0] for rows in errs.values() for r in rows})
    table.notes.append(f"{'error vs n':18s} " + " ".join(f"{n:>8d} " for n in sizes))
    for (kind, case), rows in errs.items():
        by_n = {r[0]: r for r in rows}
        cells = [(f"{by_n[n][1]:8.4f}" + ("*" if by_n[n][2] else " ")) if n in by_n else "       -" for n in sizes]
        table.notes.append(f"{kind} {case:16s} " + " ".join(cells))
    table.notes.append("* = atoms rearranged (not on the elastic branch); error = max|ds - ds_CB| / max|ds_CB|")
    # how the interior follows the frame: uniaxial case, strain of the interior atoms (> a from the faces)
    # over the strain of the frame's mean deformation, along the load (11) and across it (22, in %)
    table.notes.append("interior strain in the uniaxial case: e11_core / e11_frame, and e22_core (%) where the "
                       "frame's mean e22 is 0")
    table.notes.append(f"{'n':18s} " + " ".join(f"{n:>16d}" for n in sizes))
    for kind in study.results:
        cells = []
        for n in sizes:
            if n not in study.results[kind] or n < 4:  # n < 4: no atom farther than a from the faces
                cells.append(f"{'-':>16s}")
                continue
            r, r0 = study.get(kind, n).records["uniaxial 1%"], study.get(kind, n).records["I"]
            frame = r.F_frame @ np.linalg.inv(r0.F_frame) - np.eye(3)
            core = r.F_core - np.eye(3)
            cells.append(f"{core[0, 0] / frame[0, 0]:7.4f} {100 * core[1, 1]:+8.4f}")
        table.notes.append(f"{kind} {'':16s} " + " ".join(cells))
    table.wall = study.wall
    return table, errs
