"""Reference 4: the bound character D >= P >= S on a crystal, and how the gaps shrink with size.

The admissible frame motions are nested: a D state (x_q = F X_q) satisfies the
P links, and a P state satisfies S's sum (x_q - O) (x) A_q = |V| F (the + faces
are meshed as translates of the - faces). So the relaxed energies obey
``E_D(F) >= E_P(F) >= E_S(F)`` for every F, exactly for exact constraints; the
penalties relax each constraint by about its penalty energy, which is the
tolerance here. Reported as energy densities (E_K - E_K') / |V| per size, with
the observed order of their decay in 1/n.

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
from rvelab.validate.study import LOAD_CASES

MEV = 1e3


def _energy_case_names():
    return ["I"] + list(LOAD_CASES)


def run(study, quick=True):
    t0 = time.perf_counter()
    table = Table("bounds", "4. Bounds D >= P >= S on the fcc Cu RVE (relaxed energies) and the gaps against size")
    common = sorted(set(study.sizes("D")) & set(study.sizes("P")) & set(study.sizes("S")))
    gaps = {("D", "P"): [], ("P", "S"): []}
    for n in common:
        res = {k: study.get(k, n) for k in "DPS"}
        vol = res["D"].records["I"].volume
        for hi, lo in gaps:
            worst = None
            for case in _energy_case_names():
                rh, rl = res[hi].records[case], res[lo].records[case]
                if rh.slipped() or rl.slipped():
                    continue
                gap = rh.energy - rl.energy
                allowance = rh.penalty_energy + rl.penalty_energy
                if worst is None or gap - (-allowance) < worst[0] - (-worst[1]):
                    worst = (gap, allowance, case)
            gap, allowance, case = worst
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
            table.add(Row.info(f"(E_{hi} - E_{lo})(F=I) / |V|: order of decay in 1/n ({ns[0]}..{ns[-1]})", p, 1.0, "",
                               "gaps " + ", ".join(f"n={k}: {v * MEV:.4f} meV/Å^3" for k, v in rows)))
    table.wall = time.perf_counter() - t0
    return table, gaps
