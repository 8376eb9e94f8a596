"""The analytic EAM tables (rvelab.potentials) against closed forms, lattice sums, LAMMPS and ASE.

* table in LAMMPS = direct numpy sum over all pairs (energy, forces, virial) for
  a strained, rattled periodic cell and the same atoms as a cluster: every
  metal of Table 3 and the thesis's 2D Al EAM (a triangular monolayer);
* Sutton & Chen's parameters reproduce their own fit at full range: the fcc
  lattice is in equilibrium at a, and the cohesive energy is the measured one
  (with Au's epsilon as published; the thesis's printed value gives 10x);
* LAMMPS's periodic box with the table has the lattice sums' zero-pressure
  lattice constant and Born elastic constants at the thesis's cutoff 2.1 a;
* ASE's EAM calculator reading the same table agrees with LAMMPS;
* bad input gets a clear error.
"""

import numpy as np
import pytest

from rvelab.errors import SetupError
from rvelab.potentials import HUANG_EAM, SUTTON_CHEN, LatticeSum, analytic_form, evaluate_direct, write_setfl
from rvelab.potentials.tables import analytic_table
from rvelab.validate.lammps_atoms import evaluate

#: measured: energy <= 4e-13, forces <= 2.3e-9, virial <= 1.1e-9 (largest difference / largest value)
ENERGY_TOL, FORCE_TOL = 1e-11, 1e-8
F_STRAIN = np.array([[1.01, 0.02, 0.0], [0.0, 0.99, 0.01], [0.0, 0.0, 1.0]])  # upper triangular
#: cohesive energies, eV/atom (Kittel, Introduction to Solid State Physics, Table 3.1)
COHESIVE = {"Al": 3.39, "Au": 3.81, "Pb": 2.03, "Ag": 2.95, "Cu": 3.49}


@pytest.fixture(autouse=True)
def _tables(tmp_path, monkeypatch):
    monkeypatch.setenv("RVELAB_POTENTIALS", str(tmp_path / "tables"))


def fcc_positions(a, cells, F, rattle, seed):
    """(positions, cell) of cells^3 fcc unit cells, strained by F and rattled."""
    base = np.array([[0, 0, 0], [0, 0.5, 0.5], [0.5, 0, 0.5], [0.5, 0.5, 0]])
    grid = np.array([[i, j, k] for i in range(cells) for j in range(cells) for k in range(cells)])
    x = a * (grid[:, None, :] + base[None]).reshape(-1, 3)
    x += np.random.default_rng(seed).uniform(-rattle, rattle, x.shape)
    cell = a * cells * np.eye(3)
    return x @ F.T, cell @ F.T


def triangular_positions(d, cells, F, rattle, seed):
    """(positions, cell) of a periodic triangular monolayer (z = 0, a tall cell in z)."""
    a1, a2 = np.array([d, 0, 0]), np.array([d / 2, d * np.sqrt(3) / 2, 0])
    x = np.array([i * a1 + j * a2 for i in range(cells) for j in range(cells)])
    x[:, :2] += np.random.default_rng(seed).uniform(-rattle, rattle, (len(x), 2))
    cell = np.array([cells * a1, cells * a2, [0, 0, 40.0]])
    F2 = F.copy()
    F2[2] = [0, 0, 1]
    F2[:, 2] = [0, 0, 1]
    return x @ F2.T, cell @ F2.T


def relative(a, b):
    return float(np.abs(np.asarray(a) - np.asarray(b)).max() / np.abs(np.asarray(b)).max())


def compare_with_direct(form, x, cell, tmp_path):
    path = write_setfl(form, tmp_path)
    rc = form.default_cutoff()
    pair = f"pair_style eam/alloy\npair_coeff * * {path} {form.symbol}"
    for periodic in (True, False):
        xs = x if periodic else x - x.min(axis=0) + 10.0
        box = cell if periodic else np.diag(np.ptp(xs, axis=0) + 20.0 + [0, 0, 10.0])
        lmp = evaluate(xs, box, periodic, form.mass, pair)
        ref = evaluate_direct(form, xs, rc, cell if periodic else None)
        what = f"{form.name} {getattr(form, 'label', form.symbol)} {'periodic' if periodic else 'cluster'}"
        assert abs(lmp.energy - ref.energy) <= ENERGY_TOL * abs(ref.energy), what
        assert relative(lmp.forces, ref.forces) <= FORCE_TOL, what
        assert relative(lmp.virial, ref.virial) <= FORCE_TOL, what


@pytest.mark.parametrize("metal", sorted(SUTTON_CHEN))
def test_sutton_chen_table_equals_direct_sum(metal, tmp_path):
    form = SUTTON_CHEN[metal]
    x, cell = fcc_positions(form.a, 4, F_STRAIN, 0.08, seed=3)
    compare_with_direct(form, x, cell, tmp_path)


def test_huang_2d_table_equals_direct_sum(tmp_path):
    form = HUANG_EAM["Al-2d"]
    spacing = LatticeSum(form, "triangular", form.default_cutoff()).equilibrium()
    x, cell = triangular_positions(spacing, 10, F_STRAIN, 0.08, seed=4)
    compare_with_direct(form, x, cell, tmp_path)


def test_direct_forces_are_the_energy_gradient():
    """The reference itself: forces = -dE/dx and virial = -dE/dF F^T by central differences."""
    form = SUTTON_CHEN["Cu"]
    x, cell = fcc_positions(form.a, 3, F_STRAIN, 0.1, seed=5)
    rc = 1.3 * form.a  # small: 3^3 cells, fast
    ref = evaluate_direct(form, x, rc, cell)
    h = 1e-5
    for atom, k in ((0, 0), (17, 2), (50, 1)):
        xp, xm = x.copy(), x.copy()
        xp[atom, k] += h
        xm[atom, k] -= h
        fd = -(evaluate_direct(form, xp, rc, cell).energy - evaluate_direct(form, xm, rc, cell).energy) / (2 * h)
        assert fd == pytest.approx(ref.forces[atom, k], rel=1e-6, abs=1e-8)
    for a, b in ((0, 0), (0, 2), (1, 2)):
        dF = np.zeros((3, 3))
        dF[a, b] = h
        ep = evaluate_direct(form, x @ (np.eye(3) + dF).T, rc, cell @ (np.eye(3) + dF).T).energy
        em = evaluate_direct(form, x @ (np.eye(3) - dF).T, rc, cell @ (np.eye(3) - dF).T).energy
        assert -(ep - em) / (2 * h) == pytest.approx(ref.virial[a, b], rel=1e-6, abs=1e-7)


@pytest.mark.parametrize("metal", sorted(SUTTON_CHEN))
def test_sutton_chen_full_range_fit(metal):
    """Untruncated sums: a0 = a (c has 5 digits) and the measured cohesive energy."""
    form = SUTTON_CHEN[metal]
    p = LatticeSum(form).properties()
    assert p.length == pytest.approx(form.a, rel=2e-5)
    assert -p.energy == pytest.approx(COHESIVE[metal], rel=0.02)


def test_au_epsilon_as_printed_gives_ten_times_the_cohesive_energy():
    from dataclasses import replace

    printed = replace(SUTTON_CHEN["Au"], epsilon=1.2793e-1)
    assert -LatticeSum(printed).properties().energy == pytest.approx(10 * COHESIVE["Au"], rel=0.02)


@pytest.mark.parametrize("metal", ["Al", "Cu", "Ag"])
def test_lammps_box_equals_lattice_sums(metal, tmp_path):
    """At r_c = 2.1 a: LAMMPS's relaxed box and +-1e-4 strains = lattice sums and Born constants."""
    from rvelab.validate.materials import EAMMaterial
    from rvelab.validate.periodic_box import PeriodicBox

    form = SUTTON_CHEN[metal]
    sums = LatticeSum(form, cutoff=form.default_cutoff()).properties()
    path = write_setfl(form, tmp_path)
    material = EAMMaterial(metal, metal, str(path), form.mass, form.a, *sums.moduli)
    with PeriodicBox(material, cells=4) as box:
        a0 = box.relax_lattice()
        moduli = box.elastic_constants(1e-4)
    assert a0 == pytest.approx(sums.length, rel=1e-7)
    assert a0 != pytest.approx(form.a, rel=1e-4)  # the cutoff moves the lattice constant away from a
    np.testing.assert_allclose(moduli, sums.moduli, rtol=2e-5)


def test_ase_reads_the_table_as_lammps_does(tmp_path):
    EAM = pytest.importorskip("ase.calculators.eam").EAM
    from ase import Atoms

    form = SUTTON_CHEN["Cu"]
    path = write_setfl(form, tmp_path)
    x, cell = fcc_positions(form.a, 4, F_STRAIN, 0.05, seed=6)
    atoms = Atoms("Cu" * len(x), positions=x, cell=cell, pbc=True)
    atoms.calc = EAM(potential=str(path))
    lmp = evaluate(x, cell, True, form.mass, f"pair_style eam/alloy\npair_coeff * * {path} Cu")
    assert atoms.get_potential_energy() == pytest.approx(lmp.energy, rel=1e-9)
    assert relative(atoms.get_forces(), lmp.forces) <= 1e-6
    assert relative(-atoms.get_stress(voigt=False) * atoms.get_volume(), lmp.virial) <= 1e-6


def test_scene_tables_are_written_once_per_content(tmp_path):
    p1, form = analytic_table("sutton-chen", "Cu")
    p2, _ = analytic_table("sutton-chen", "Cu", 2.1 * 3.61)
    p3, _ = analytic_table("sutton-chen", "Cu", 8.0)
    assert p1 == p2 and p1 != p3 and p1.is_file() and p3.is_file()
    assert float(p3.read_text().splitlines()[4].split()[4]) == 8.0


def test_bad_input_is_named():
    with pytest.raises(SetupError, match=r"sutton-chen has no parameters for 'Fe'.*Al, Au, Pb, Ag, Cu"):
        analytic_form("sutton-chen", "Fe")
    with pytest.raises(SetupError, match=r"unknown analytic potential 'tersoff'"):
        analytic_form("tersoff", "Si")
    with pytest.raises(SetupError, match=r"cutoff 2\.0 Å must exceed the nearest-neighbour distance 2\.5527"):
        write_setfl(SUTTON_CHEN["Cu"], "unused.eam.alloy", cutoff=2.0)


def test_scenes_use_the_opt_variant_which_gives_the_same_sums(tmp_path):
    """Scenes run eam/alloy/opt (faster): energy, forces and virial equal plain eam/alloy's to round-off."""
    from rvelab.models import EAM_PAIR_STYLE, potential_commands

    lines = potential_commands({"style": "eam/alloy", "analytic": "sutton-chen", "parameters": "Ag"})
    assert lines[0] == EAM_PAIR_STYLE == "pair_style eam/alloy/opt"
    form = SUTTON_CHEN["Ag"]
    x, cell = fcc_positions(form.a, 4, F_STRAIN, 0.08, seed=7)
    opt = evaluate(x, cell, True, form.mass, "\n".join(lines))
    plain = evaluate(x, cell, True, form.mass, "pair_style eam/alloy\n" + lines[1])
    assert abs(opt.energy - plain.energy) <= 1e-13 * abs(plain.energy)
    assert relative(opt.forces, plain.forces) <= 1e-13 and relative(opt.virial, plain.virial) <= 1e-13


def test_surface_density_table_equals_the_direct_sum_with_scaled_surface_densities(tmp_path):
    """The eam/fs table of the correction (8.21-8.22): type-2 atoms see k rho, by the direct sum with k_i."""
    from rvelab.potentials.surface import densities, setfl_of_form, surface_factor, write_surface_fs

    form = SUTTON_CHEN["Cu"]
    x, cell = fcc_positions(form.a, 3, F_STRAIN, 0.08, seed=8)
    x = x - x.min(axis=0) + 10.0
    surface = np.zeros(len(x), dtype=bool)
    surface[::3] = True  # any subset: the identity does not depend on which atoms
    rc = form.default_cutoff()
    k = surface_factor(densities(x, form.density, rc), surface)
    assert k == pytest.approx(np.mean(densities(x, form.density, rc)[~surface])
                              / np.mean(densities(x, form.density, rc)[surface]))
    path = write_surface_fs(setfl_of_form(form), k, tmp_path / "cu.eam.fs")
    types = np.where(surface, 2, 1)
    lmp = evaluate(x, np.diag(np.ptp(x, axis=0) + 30.0), False, form.mass,
                   f"pair_style eam/fs\npair_coeff * * {path} Cu Cu_s", types=types)
    ref = evaluate_direct(form, x, rc, None, density_factor=np.where(surface, k, 1.0))
    assert abs(lmp.energy - ref.energy) <= ENERGY_TOL * abs(ref.energy)
    assert relative(lmp.forces, ref.forces) <= FORCE_TOL and relative(lmp.virial, ref.virial) <= FORCE_TOL
    plain = evaluate_direct(form, x, rc, None)
    assert abs(plain.energy - ref.energy) > 1e-3 * abs(ref.energy)  # the correction changes the energy


def test_a_scene_with_the_surface_correction_types_its_frame_atoms_and_runs(tmp_path):
    """[potential] surface_density: frame atoms are type 2, the eam/fs table carries the k of the RVE as built."""
    from pathlib import Path

    from rvelab.cli import main
    from rvelab.frame import Frame
    from rvelab.potentials.surface import densities, read_setfl, surface_factor
    from rvelab.structure import read_data_positions

    root = Path(__file__).resolve().parents[1]
    text = (root / "inputs" / "scenes" / "cu-static-quick.toml").read_text()
    text = text.replace('elements = ["Cu"]', 'elements = ["Cu"]\nsurface_density = true')
    scene = tmp_path / "surface.toml"
    scene.write_text(text)
    out = tmp_path / "surface.h5"
    assert main(["run", str(scene), "--out", str(out)]) == 0
    work = out.with_suffix(".work")
    data = (work / "rve.data").read_text()
    assert "2 atom types" in data
    ids, x = read_data_positions(work / "rve.data")
    tags = Frame.read(work / "rve.frame").tags
    types = {int(w[0]): int(w[1]) for w in (line.split() for line in data.split("Atoms # atomic")[1].splitlines())
             if len(w) == 5}
    assert all(types[t] == 2 for t in tags) and sum(v == 1 for v in types.values()) == len(ids) - len(tags)
    from rvelab.engine import potentials_dir

    table = read_setfl(Path(potentials_dir()) / "Cu_mishin1.eam.alloy")
    k = surface_factor(densities(x, table.density, table.cutoff), np.isin(ids, tags))
    written = list((tmp_path / "tables").glob("Cu_mishin1_surface_*.eam.fs"))
    assert len(written) == 1 and f"k = {k!r}" in written[0].read_text().splitlines()[1]
