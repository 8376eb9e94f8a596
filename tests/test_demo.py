"""The default scene (``rvelab demo``), and the public RVE object on a Cu crystal under D."""

import time

import h5py
import numpy as np

from rvelab.build import fcc_cube
from rvelab.cli import default_scene, main
from rvelab.frame import Frame
from rvelab.lammps_rve import LammpsRVE
from rvelab.results import ResultFile
from rvelab.scene import load_scene
from systems import CU_LATTICE, CU_MASS


def load_path(compression=0.02, shear=0.04, steps=4):
    """F = I, then uniaxial compression, then simple shear at that compression."""
    path = [np.eye(3)]
    for s in np.linspace(0, 1, steps + 1)[1:]:
        f = np.eye(3)
        f[0, 0] = 1 - s * compression
        path.append(f)
    for s in np.linspace(0, 1, steps + 1)[1:]:
        f = path[steps].copy()
        f[0, 1] = s * shear
        path.append(f)
    return path


def run_cu_under_D(out, cells=4, penalty=50.0):
    """A 4^3-cell fcc Cu cube relaxed free, then driven along :func:`load_path` under D, minimised
    after every increment, each step appended to ``out``."""
    rve = fcc_cube(cells, CU_LATTICE, mass=CU_MASS)
    rve.write(out.parent / "cu")
    # relaxed free before the fix exists; that cluster, with its frame re-referenced, is F = 1
    with LammpsRVE("D", out.parent / "cu" / "rve.frame", data=out.parent / "cu" / "rve.data", units="metal",
                   interactions=["pair_style eam/alloy", "pair_coeff * * Cu_mishin1.eam.alloy Cu",
                                 "min_style cg"], relax_free=1e-8,
                   neighbor=1.0, penalty=[penalty], fix_options="remap yes") as sim, \
            ResultFile(out, {"units": "metal", "stress_unit": "bar"}) as res:
        for f in load_path():
            t0 = time.perf_counter()
            sim.set_F(f)
            steps = sim.minimize(0.0, 1e-8, 2000, 20000)
            o = sim.output(0).in_pressure_units(sim.nktv2p)
            res.append("D", {"F": f, "sigma": o.sigma, "P": o.P, "volume": o.volume, "residual": o.residual,
                             "penalty_energy": o.energy, "potential_energy": sim.get_property("potential_energy"),
                             "relax_steps": steps, "wall_time": time.perf_counter() - t0})
    return out


def test_cu_crystal_under_D_through_the_rve_object(tmp_path):
    out = run_cu_under_D(tmp_path / "demo.h5")
    path = load_path()
    with h5py.File(out) as h5:
        assert h5.attrs["units"] == "metal" and h5.attrs["stress_unit"] == "bar"
        d = h5["D"]
        np.testing.assert_allclose(d["F"][:], np.array(path))
        sigma, volume, steps = d["sigma"][:], d["volume"][:], d["relax_steps"][:]
    assert sigma.shape == (len(path), 3, 3)
    assert np.abs(sigma[0]).max() * 1e-4 < 1e-3  # the relaxed reference carries no stress (GPa)
    assert sigma[4, 0, 0] < 0
    # compression lowers sigma11 by about C11 * strain (Cu: C11 = 170 GPa) per increment
    dsig = np.diff(sigma[:5, 0, 0]) * 1e-4  # GPa per 0.5% compression
    assert np.all(dsig < -0.5) and np.all(dsig > -2.0)
    # shear loads sigma12 positive and monotonically
    assert np.all(np.diff(sigma[4:, 0, 1]) > 0)
    # |V| of the relaxed cluster's frame: a little below the perfect lattice's (surface relaxation)
    v0 = Frame.read(tmp_path / "cu" / "reference.frame").rves[0].volume
    assert 0.9 < v0 / (4 * 3.615) ** 3 < 1.0
    np.testing.assert_allclose(volume, [np.linalg.det(f) * v0 for f in path], rtol=1e-12)
    assert np.all(steps >= 1) and np.all(steps < 2000)


def test_demo_runs_the_packaged_default_scene(tmp_path):
    """``rvelab demo --quick`` is the default scene's quick variant: D >= P >= S in compression."""
    out = tmp_path / "q.h5"
    assert main(["demo", "--quick", "--out", str(out)]) == 0
    full, quick = load_scene(default_scene()), load_scene(default_scene(quick=True))
    assert full.name == "default" and quick.name == "default-quick"
    with h5py.File(out) as h5:
        assert h5.attrs["scene_name"] == "default-quick"
        s11 = {c: h5[c]["sigma"][:, 0, 0] for c in "DPS"}
        n = quick["load"]["compression_steps"] + 1
        assert len(s11["D"]) == n + quick["load"]["shear_steps"]
    # compression is negative; the bound character D >= P >= S holds in magnitude
    assert np.all(s11["D"][1:n] <= s11["P"][1:n]) and np.all(s11["P"][1:n] <= s11["S"][1:n] + 1e-12)
    assert s11["D"][n - 1] < 0
    assert out.with_suffix(".png").stat().st_size > 20_000
