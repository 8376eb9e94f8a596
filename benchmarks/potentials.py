"""The analytic EAM tables of rvelab.potentials: accuracy and the metals' properties.

Prints the markdown tables of doc/potentials.md:

1. each table in LAMMPS against the direct numpy sum over all pairs (energy,
   forces, virial) on a strained, rattled periodic cell and the same atoms as a
   cluster; ASE's EAM calculator reading the same table against LAMMPS;
2. per Sutton–Chen metal of Table 3: the full-range fit (a0, cohesive energy),
   the lattice constant and C11, C12, C44 at the thesis's r_c = 2.1 a from
   lattice sums and from LAMMPS's periodic box, at a long cutoff (12 a), and
   the measured values;
3. the thesis's Huang et al. Al sets on their lattices.

``python benchmarks/potentials.py`` (about a minute).
"""

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from test_potentials import F_STRAIN, fcc_positions, relative, triangular_positions  # noqa: E402

from rvelab.potentials import HUANG_EAM, SUTTON_CHEN, LatticeSum, evaluate_direct, write_setfl  # noqa: E402
from rvelab.validate.lammps_atoms import evaluate  # noqa: E402
from rvelab.validate.materials import EV_A3_GPA, EAMMaterial  # noqa: E402
from rvelab.validate.periodic_box import PeriodicBox  # noqa: E402

#: Kittel, Introduction to Solid State Physics (8th ed.): cohesive energy (eV/atom, Table 3.1),
#: C11, C12, C44 (GPa, room temperature, Table 3.3 ff.)
MEASURED = {"Al": (3.39, 106.8, 60.7, 28.2), "Au": (3.81, 192.3, 163.1, 42.0), "Pb": (2.03, 49.5, 42.3, 14.9),
            "Ag": (2.95, 124.0, 93.4, 46.1), "Cu": (3.49, 168.4, 121.4, 75.4)}
LONG = 12.0  # a: the long cutoff for the converged constants


def accuracy(work):
    rows = ["| table | configuration | atoms | energy | forces | virial |", "|---|---|---|---|---|---|"]
    cases = [(f, *fcc_positions(f.a, 4, F_STRAIN, 0.08, 3)) for f in SUTTON_CHEN.values()]
    al2 = HUANG_EAM["Al-2d"]
    cases.append((al2, *triangular_positions(LatticeSum(al2, "triangular", al2.default_cutoff()).equilibrium(),
                                             10, F_STRAIN, 0.08, 4)))
    for form, x, cell in cases:
        path = write_setfl(form, work)
        pair = f"pair_style eam/alloy\npair_coeff * * {path} {form.symbol}"
        for periodic in (True, False):
            xs = x if periodic else x - x.min(axis=0) + 10.0
            box = cell if periodic else np.diag(np.ptp(xs, axis=0) + 30.0)
            lmp = evaluate(xs, box, periodic, form.mass, pair)
            ref = evaluate_direct(form, xs, form.default_cutoff(), cell if periodic else None)
            rows.append(f"| {form.name} {getattr(form, 'label', form.symbol)} | "
                        f"{'periodic' if periodic else 'cluster'} | {len(x)} | "
                        f"{abs(lmp.energy - ref.energy) / abs(ref.energy):.1e} | "
                        f"{relative(lmp.forces, ref.forces):.1e} | {relative(lmp.virial, ref.virial):.1e} |")
    return rows


def ase_agreement(work):
    from ase import Atoms
    from ase.calculators.eam import EAM

    rows = ["| table | energy | forces | virial |", "|---|---|---|---|"]
    for form in SUTTON_CHEN.values():
        path = write_setfl(form, work)
        x, cell = fcc_positions(form.a, 4, F_STRAIN, 0.05, 6)
        atoms = Atoms(form.symbol * len(x), positions=x, cell=cell, pbc=True)
        atoms.calc = EAM(potential=str(path))
        lmp = evaluate(x, cell, True, form.mass, f"pair_style eam/alloy\npair_coeff * * {path} {form.symbol}")
        rows.append(f"| sutton-chen {form.symbol} | {abs(atoms.get_potential_energy() - lmp.energy) / abs(lmp.energy):.1e} | "
                    f"{relative(atoms.get_forces(), lmp.forces):.1e} | "
                    f"{relative(-atoms.get_stress(voigt=False) * atoms.get_volume(), lmp.virial):.1e} |")
    return rows


def metals(work):
    head = ["| metal | a (Table 3) | a0 full range | E_coh full range | E_coh measured | a0 at 2.1 a: sums / LAMMPS box "
            "| E_coh at 2.1 a | C11 C12 C44 at 2.1 a: sums | LAMMPS box | at 12 a | measured |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    for sym, form in SUTTON_CHEN.items():
        full = LatticeSum(form).properties()
        cut = LatticeSum(form, cutoff=form.default_cutoff()).properties()
        long = LatticeSum(form, cutoff=LONG * form.a).properties()
        path = write_setfl(form, work)
        with PeriodicBox(EAMMaterial(sym, sym, str(path), form.mass, form.a, 0, 0, 0), cells=4) as box:
            a_box = box.relax_lattice()
            c_box = np.array(box.elastic_constants(1e-4)) * EV_A3_GPA
        gpa = lambda c: " / ".join(f"{v * EV_A3_GPA:.1f}" for v in c)  # noqa: E731
        ec, *cm = MEASURED[sym]
        head.append(f"| {sym} | {form.a} | {full.length:.5f} | {-full.energy:.3f} | {ec} | "
                    f"{cut.length:.5f} / {a_box:.5f} | {-cut.energy:.3f} | {gpa(cut.moduli)} | "
                    f"{' / '.join(f'{v:.1f}' for v in c_box)} | {gpa(long.moduli)} | "
                    f"{' / '.join(str(v) for v in cm)} |")
    return head


def huang():
    rows = ["| set | lattice | r* | zero-pressure length | energy per atom | C11 C12 C44 | ",
            "|---|---|---|---|---|---|"]
    for key, form in HUANG_EAM.items():
        lattice, unit = ("triangular", "eV/Å²") if key.endswith("2d") else ("fcc", "GPa")
        p = LatticeSum(form, lattice, form.default_cutoff()).properties(form.r_star * (1.25 if lattice == "fcc" else 1))
        scale = EV_A3_GPA if lattice == "fcc" else 1.0
        rows.append(f"| {key} | {lattice} | {form.r_star} | {p.length:.5f} Å | {p.energy:.4f} eV | "
                    f"{' / '.join(f'{c * scale:.4g}' for c in p.moduli)} {unit} |")
    return rows


def main():
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for title, rows in (("Tables against the direct sum (largest difference / largest value)", accuracy(work)),
                            ("ASE's EAM calculator against LAMMPS, same table", ase_agreement(work)),
                            ("Sutton–Chen metals", metals(work)),
                            ("Huang et al.'s Al sets", huang())):
            print(f"\n### {title}\n")
            print("\n".join(rows))
    print(f"\n({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
