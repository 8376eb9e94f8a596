"""The thesis's surface-density correction (8.21-8.22): its effect on sigma(F = 1) and on the Cauchy-Born error.

For Mishin's Cu EAM (the validation's material, doc/validation.md table 2) and
fcc RVEs of n^3 cells under D and P at 0 K, with and without the correction
(rvelab.potentials.surface; k fixed at the RVE as built), side by side:

* sigma_11(F = 1) of the perfect-lattice cut held by the frame: the surface
  stress the frame carries (the validation's prestress, ~ 1/n);
* the Cauchy-Born error of table 2's uniaxial case, F = 1 + 0.01 e1 (x) e1:
  |(sigma(F) - sigma(1)) - (sigma_CB(F_f) - sigma_CB(1))| / |largest CB component|.

``python benchmarks/surface_density.py [--sizes 4 6 8]`` prints the markdown table of doc/potentials.md.
"""

import argparse
import time

import numpy as np

from rvelab.validate.crystal_rve import CrystalRVE
from rvelab.validate.materials import CU_MISHIN, EV_A3_GPA
from rvelab.validate.references import cauchy_born_stress

F_CASE = np.diag([1.01, 1.0, 1.0])


def case(n, kind, corrected):
    t0 = time.perf_counter()
    with CrystalRVE(n, kind, surface_density=corrected) as rve:
        ref = rve.relax(np.eye(3))
        rec = rve.relax(F_CASE)
        k = getattr(rve, "surface_factor", None)
    cb = cauchy_born_stress(CU_MISHIN, rec.F_frame) - cauchy_born_stress(CU_MISHIN, np.eye(3))
    change = rec.sigma - ref.sigma
    err = float(np.abs(change - cb).max() / np.abs(cb).max())
    return ref.sigma[0, 0] * EV_A3_GPA, err, k, time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[4, 6, 8])
    args = ap.parse_args()
    print("| n | constraint | k | sigma_11(F = 1) without / with (GPa) | Cauchy-Born error without / with |")
    print("|---|---|---|---|---|")
    for n in args.sizes:
        for kind in ("D", "P"):
            s0, e0, _, t0 = case(n, kind, False)
            s1, e1, k, t1 = case(n, kind, True)
            print(f"| {n} | {kind} | {k:.4f} | {s0:.4g} / {s1:.4g} | {e0:.3e} / {e1:.3e} |  ({t0 + t1:.0f} s)",
                  flush=True)


if __name__ == "__main__":
    main()
