"""Scenes run end to end: HDF5 schema, quasi-static convergence, bounds D >= P >= S."""

import json

import h5py
import numpy as np
import pytest

from rvelab.driver import run_scene
from rvelab.loadpath import build_path
from rvelab.cli import default_scene
from rvelab.scene import load_scene

SCENES = "inputs/scenes"
SCHEMA = {"F": (3, 3), "sigma": (3, 3), "P": (3, 3), "volume": (), "kinetic_energy": (),
          "potential_energy": (), "relax_steps": (), "wall_time": ()}


def check_schema(h5, scene, extra=()):
    assert h5.attrs["scene"] == scene.text
    assert h5.attrs["units"] == scene["scene"]["units"]
    assert h5.attrs["rvelab_version"] and h5.attrs["lammps_version"].startswith("2025.7.22")
    assert h5.attrs["numpy_version"] == np.__version__ and h5.attrs["platform"]
    assert json.loads(h5.attrs["constraints"]) == scene["constraints"]["run"]
    n = None
    for c in scene["constraints"]["run"]:
        g = h5[c]
        for name, shape in list(SCHEMA.items()) + [(e, ()) for e in extra]:
            assert g[name].shape[1:] == shape, (c, name)
            n = g[name].shape[0] if n is None else n
            assert g[name].shape[0] == n
    return n


def ordered(s, path):
    """D >= P >= S on |sigma_11| at every step and on the driven shear component once sheared."""
    for k, f in enumerate(path):
        if k == 0:
            continue
        sheared = np.abs(f - np.diag(np.diag(f))).max() > 0
        comps = [(0, 0)] + ([tuple(np.argwhere(np.abs(f - np.diag(np.diag(f))) > 0)[0])] if sheared else [])
        for i, j in comps:
            d, p, t = (abs(s[c][k, i, j]) for c in "DPS")
            assert d >= p >= t, (k, (i, j), d, p, t)


@pytest.mark.parametrize("name,extra", [("granular-3d-quick", ("coordination",)),
                                        ("granular-2d-quick", ("coordination",)),
                                        ("cu-static-quick", ())])
def test_scene_runs_end_to_end_with_schema_and_bounds(tmp_path, name, extra):
    scene = load_scene(f"{SCENES}/{name}.toml")
    out = run_scene(scene, tmp_path / f"{name}.h5", progress=lambda line: None)
    dim = 2 if "2d" in name else 3
    path = np.concatenate([np.eye(3)[None], build_path(scene["load"], dim)])
    with h5py.File(out) as h5:
        n = check_schema(h5, scene, extra)
        assert n == len(path)
        s = {c: h5[c]["sigma"][:] for c in "DPS"}
        for c in "DPS":
            np.testing.assert_array_equal(h5[c]["F"][:], path)
            assert np.abs(s[c][0]).max() < 1e-6 * np.abs(s[c]).max()  # F = 1 is stress-free
            if scene.kind == "granular":
                g = h5[c]
                # every recorded step converged: E_kin / E_kin,max <= tol (or nothing moved)
                conv = g["converged"][:] == 1.0
                assert conv[1:].all(), c
                assert not g["frozen"][:].any(), c  # a converged step never ended frozen
                ratio = g["kinetic_energy"][:] / np.maximum(g["kinetic_energy_max"][:], 1e-300)
                assert np.all((ratio <= scene["relax"]["tol"]) | (g["kinetic_energy_max"][:] < 1e-20))
                assert len(g["relaxation"]) == n
                # contact fabric: a unit-trace tensor; its rose counts every contact once
                np.testing.assert_allclose(np.trace(g["fabric"][-1]), 1.0, rtol=1e-12)
                assert g["rose"].shape == (n, 18) and g["rose"][-1].sum() > 0
                if scene["relax"]["method"] == "cundall":
                    # Cundall's damping relaxes to static equilibrium: the bulk particles'
                    # mean resultant is a small part of the mean contact force
                    assert np.all(g["unbalanced_force"][1:] < 1e-2), (c, g["unbalanced_force"][:])
    ordered(s, path)
    assert s["D"][-1][0, 0] < 0  # compression is negative


def test_default_scene_first_load_steps_converge_and_keep_the_bounds(tmp_path):
    """The README's scene: every compression step relaxes to E_kin/E_kin,max <= tol, D >= P >= S."""
    scene = load_scene(default_scene())
    out = run_scene(scene, tmp_path / "default.h5", progress=lambda line: None)
    path = np.concatenate([np.eye(3)[None], build_path(scene["load"], 3)])
    first = scene["load"]["compression_steps"] + 1
    with h5py.File(out) as h5:
        check_schema(h5, scene, ("coordination",))
        s = {c: h5[c]["sigma"][:first] for c in "DPS"}
        for c in "DPS":
            g = h5[c]
            assert np.all(g["converged"][:first] == 1.0), c
            ratio = g["kinetic_energy"][:first] / np.maximum(g["kinetic_energy_max"][:first], 1e-300)
            assert np.all((ratio <= scene["relax"]["tol"]) | (g["kinetic_energy_max"][:first] < 1e-20))
    ordered(s, path[:first])
    assert s["D"][-1][0, 0] < 1.2 * s["P"][-1][0, 0] < 0  # a clear gap at 300 spheres


def test_cli_run_and_plot_write_the_files(tmp_path):
    from rvelab.cli import main

    out = tmp_path / "cu.h5"
    assert main(["run", f"{SCENES}/cu-static-quick.toml", "--out", str(out)]) == 0
    assert out.exists() and out.with_suffix(".png").stat().st_size > 20_000
    png = tmp_path / "again.png"
    assert main(["plot", str(out), "--out", str(png)]) == 0
    assert png.stat().st_size > 20_000
    # a bad scene is a message and exit code 2, not a traceback
    bad = tmp_path / "bad.toml"
    bad.write_text(open(f"{SCENES}/cu-static-quick.toml").read() + "\n[relax]\ntol = 1e-6\n")
    assert main(["run", str(bad), "--out", str(tmp_path / "bad.h5")]) == 2


def test_md_scene_records_time_averages_with_error_bars(tmp_path):
    scene = load_scene(f"{SCENES}/cu-md-quick.toml")
    out = run_scene(scene, tmp_path / "md.h5", progress=lambda line: None)
    with h5py.File(out) as h5:
        n = check_schema(h5, scene, ())
        assert n == 3
        for c in "DPS":
            g = h5[c]
            err, sigma = g["sigma_err"][:], g["sigma"][:]
            assert err.shape == (n, 3, 3) and np.all(err > 0)
            assert np.all(np.abs(sigma[:, 0, 0]) < 20 * err[:, 0, 0] + 1e5)  # bar: finite, sane
            assert np.all(g["kinetic_energy"][:] > 0)
            assert np.all(g["relax_steps"][:] == scene["md"]["relax_steps"] + scene["md"]["average_steps"])
        # shear loads sigma_13 beyond its error bar under every constraint
        for c in "DPS":
            s, e = h5[c]["sigma"][-1, 0, 2], h5[c]["sigma_err"][-1, 0, 2]
            assert s > 2 * e, (c, s, e)


def test_a_scene_imports_and_builds_only_what_it_needs(tmp_path):
    """A granular scene imports no ASE and no MD sampling; a 0 K scene makes no thermostat."""
    import subprocess
    import sys

    code = f"""
import sys
from rvelab.cli import default_scene
from rvelab.scene import load_scene
from rvelab import driver
for name in ("granular-2d-quick", "cu-static-quick"):
    scene = load_scene("{SCENES}/" + name + ".toml")
    driver.run_scene(scene, r"{tmp_path}/" + name + ".h5", progress=lambda line: None)
print("ase" in sys.modules, "rvelab.sampling" in sys.modules, "rvelab.relax" in sys.modules)
"""
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]
    ase, sampling, relax = run.stdout.split()[-3:]
    assert (ase, sampling, relax) == ("False", "False", "True")


def test_a_refused_constraint_leaves_its_reason_in_the_file_and_runs_once_mended(tmp_path):
    """S with a penalty unstable at the time step is refused at its setup: D stays on disk, the file
    says why (``refused_S``, which the thesis report prints); resumed with the penalty mended, S runs
    and the reason is cleared."""
    from rvelab.errors import SetupError
    from rvelab.thesis.relations import Result, criteria

    text = open(f"{SCENES}/granular-2d-quick.toml").read().replace(
        'run = ["D", "P", "S"]', 'run = ["D", "S"]\nenforce = "penalty"')
    (tmp_path / "ok.toml").write_text(text)
    (tmp_path / "bad.toml").write_text(text.replace('enforce = "penalty"', 'enforce = "penalty"\npenalty_S = [1e12]'))
    quiet = {"progress": lambda line: None}
    reference = run_scene(load_scene(tmp_path / "ok.toml"), tmp_path / "ok.h5", **quiet)
    with pytest.raises(SetupError, match=r"penalty_S = \[1000000000000\.0\] is unstable") as refusal:
        run_scene(load_scene(tmp_path / "bad.toml"), tmp_path / "run.h5", **quiet)
    with h5py.File(tmp_path / "run.h5") as h5:
        assert "S" not in h5 and len(h5["D"]["F"]) == len(build_path(load_scene(tmp_path / "ok.toml")["load"], 2)) + 1
        assert h5.attrs["refused_S"] == str(refusal.value)
    rows = criteria(Result(reference), Result(tmp_path / "run.h5"))
    assert [r.note for r in rows if r.quantity == "S: equilibrium run"] == [str(refusal.value)]
    # the same file resumed with S's penalty left to the fix
    (tmp_path / "bad.toml").write_text(text)
    run_scene(load_scene(tmp_path / "bad.toml"), tmp_path / "run.h5", resume=True, allow_changes=True, **quiet)
    with h5py.File(tmp_path / "run.h5") as h5:
        assert len(h5["S"]["F"]) == len(h5["D"]["F"]) and not h5.attrs["refused_S"]
