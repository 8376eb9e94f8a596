"""rvelab validate: the quick run passes every row; the pieces it is made of."""

import csv
import json

import numpy as np
import pytest

from rvelab.cli import main
from rvelab.validate.convergence import extrapolate, observed_order, richardson
from rvelab.validate.report import Row, Table


def test_validate_quick_passes_every_row(tmp_path, capsys):
    """The CI set of references (about 40 s on one core)."""
    assert main(["validate", "--quick", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert "validation passed" in printed and " NO" not in printed
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["passed"] and summary["quick"]
    expected = {"calculators", "lattice", "cauchy_born", "shared_boundary", "elastic", "bounds", "granular_peer",
                "runtime"}
    assert set(summary["tables"]) == expected
    for name in expected:
        with open(tmp_path / f"{name}.csv") as fh:
            rows = list(csv.DictReader(fh))
        assert rows and all(r["pass"] == "True" for r in rows)
    assert (tmp_path / "cauchy_born_error_vs_n.png").stat().st_size > 10_000
    assert (tmp_path / "granular_peer_path.png").stat().st_size > 10_000
    # the calculator rows are the 1e-8 comparisons of the issue
    with open(tmp_path / "calculators.csv") as fh:
        calc = [r for r in csv.DictReader(fh) if r["unit"] in ("eV", "eV/Å")]
    assert len(calc) == 18 and all(float(r["rel_error"]) < 1e-8 for r in calc)


def test_morse_comparison_is_sensitive_to_the_cutoff():
    """ASE's default smooth Morse against LAMMPS's sharp one differs far beyond 1e-8: the window matters."""
    from ase.calculators.morse import MorsePotential

    from rvelab.validate.calculators import F_MORSE, configurations
    from rvelab.validate.lammps_atoms import evaluate
    from rvelab.validate.materials import AL_MORSE_GW as al

    name, atoms = configurations(al.element, al.a0, F_MORSE, 0.02, 12)[0]
    lmp = evaluate(atoms.positions, atoms.cell.array, True, al.mass, al.pair_commands())
    atoms.calc = MorsePotential(epsilon=al.D, r0=al.r0, rho0=al.alpha * al.r0, rcut1=1.9,
                                rcut2=al.cutoff / al.r0)
    assert abs(atoms.get_potential_energy() - lmp.energy) / abs(lmp.energy) > 1e-4
    atoms.calc = al.calculator()
    assert abs(atoms.get_potential_energy() - lmp.energy) / abs(lmp.energy) < 1e-12


def test_order_and_extrapolation_of_a_known_series():
    n = np.array([4, 6, 8, 12])
    v = 2.0 + 0.8 / n - 0.3 / n ** 2
    assert observed_order(n, v - 2.0) == pytest.approx(1.0, abs=0.1)
    assert abs(richardson(8, v[2], 12, v[3]) - 2.0) < 0.3 / 96 * 1.01
    assert extrapolate(n, v, degree=2) == pytest.approx(2.0, abs=1e-12)
    assert np.isnan(observed_order([4], [0.1]))


def test_rows_and_tables():
    t = Table("x", "a table")
    t.add(Row.compare("a", 1.0 + 1e-9, 1.0, 1e-8, "eV"))
    t.add(Row.normwise("b", [1.0, -2.0], [1.0, -2.0 + 1e-6], 1e-8))
    t.add(Row.at_least("c", -0.5, 0.0, 1.0))
    t.add(Row.info("d", 3.0))
    assert [r.passed for r in t.rows] == [True, False, True, True]
    assert not t.passed
    text = t.format()
    assert "NO" in text and "info" in text and "a [eV]" in text
    assert t.markdown().count("\n|") == 6
