"""Reference 4: the bound character D >= P >= S on a crystal, and how the gaps shrink with size.

The admissible frame motions are nested: a D state (x_q = F X_q) satisfies the
P links, and a P state satisfies S's sum (x_q - O) (x) A_q = |V| F (the + faces
are meshed as translates of the - faces). So the relaxed energies obey
``E_D(F) >= E_P(F) >= E_S(F)`` for every F, exactly for exact constraints; the
penalties relax each constraint by about its penalty energy, which is the
tolerance here. The gaps at F = I, as energy densities (E_K - E_K') / |V|,
must shrink with every size and decay at least like n^-0.5 (surface energy over
volume would give n^-1).

The incremental stiffnesses (C11, C44 of reference 3 for each constraint) are
reported too. They are not bounded the same way: the three relaxed reference
states differ (S relaxes the free surfaces, D and P hold them), so the energy
gaps are not minimal at F = I and their curvature has no sign.
"""

import time

import numpy as np

from rvelab.validate.convergence import observed_order
from rvelab.validate.elastic import rve_constants
from rvelab.validate.report import Row, Table

MEV = 1e3
#: the gaps must shrink at every size, at least like n^-MIN_DECAY
MIN_DECAY = 0.5


def run(study):
    """``(table, gaps)``: reference 4 and the gaps at F = I, ``{(hi, lo): [(n, gap / |V|), ...]}`` (eV/Å^3).

    Uses every size that ``study`` holds for all of D, P and S; the quick and
    the full run differ only in the sizes of their study, so there is no
    ``quick`` switch here.
    """
    t0 = time.perf_counter()
    table = Table("bounds", "4. Bounds D >= P >= S on the fcc Cu RVE (relaxed energies) and the gaps against size")
    common = sorted(set(study.sizes("D")) & set(study.sizes("P")) & set(study.sizes("S")))
    gaps = {("D", "P"): [], ("P", "S"): []}
    for n in common:
        res = {k: study.get(k, n) for k in "DPS"}
        bad = {k: r.unconverged() for k, r in res.items() if r.unconverged()}
        if bad:
            what = "; ".join(f"{k} {', '.join(v)}" for k, v in bad.items())
            table.add(Row(f"n={n} relaxation", float("nan"), float("nan"), float("inf"), 0.0, False, "",
                          f"minimization stopped above ftol: {what}"))
            continue
        vol = res["D"].records["I"].volume
        for hi, lo in gaps:
            # every relaxed state on the elastic branch; the one with the smallest margin is shown
            margins = [(rh.energy - rl.energy + rh.penalty_energy + rl.penalty_energy,
                        rh.energy - rl.energy, rh.penalty_energy + rl.penalty_energy, case)
                       for case in res[hi].records
                       for rh, rl in [(res[hi].records[case], res[lo].records[case])]
                       if not (rh.slipped() or rl.slipped())]
            _, gap, allowance, case = min(margins)
            table.add(Row.at_least(f"n={n}: E_{hi} - E_{lo} (smallest over F: {case})", gap, 0.0, allowance, "eV",
                                   "tolerance = penalty energies"))
            g0 = res[hi].records["I"].energy - res[lo].records["I"].energy
            gaps[(hi, lo)].append((n, g0 / vol))
        cs = {k: rve_constants(res[k]) for k in "DPS"}
        for i, name in ((0, "C11"), (2, "C44")):
            for hi, lo in (("D", "P"), ("P", "S")):
                table.add(Row.info(f"n={n}: {name}_{hi} - {name}_{lo}", cs[hi][i] - cs[lo][i], unit="GPa",
                                   note=f"{name}_{hi} = {cs[hi][i]:.2f}, {name}_{lo} = {cs[lo][i]:.2f}"))
    for (hi, lo), rows in gaps.items():
        if len(rows) >= 2:
            ns, g = [r[0] for r in rows], [r[1] for r in rows]
            p = observed_order(ns, g)
            shrinking = bool(np.all(np.diff(g) < 0))
            row = Row.at_least(f"(E_{hi} - E_{lo})(F=I) / |V|: order of decay in 1/n ({ns[0]}..{ns[-1]})", p,
                               MIN_DECAY, 0.0, "", "gaps " + ", ".join(f"n={k}: {v * MEV:.4g}" for k, v in rows)
                               + " meV/Å^3" + ("" if shrinking else "; NOT shrinking at every size"))
            row.passed = row.passed and shrinking
            table.add(row)
    table.wall = time.perf_counter() - t0
    return table, gaps
