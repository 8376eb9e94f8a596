"""FE² at the quasi-static path floor: the contact tangent and per-RVE micro work on the thesis's quick square,
against the scheme before them, on one and two ranks, stopped and resumed."""

import json
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from rvelab.scene import load_scene
from rvelab.scene_text import set_keys

THESIS = Path(__file__).resolve().parents[1] / "inputs" / "scenes" / "thesis"
BIN = Path(sys.executable).parent
BEFORE = json.loads((Path(__file__).parent / "data" / "6.3.1-square-quick-rate-before.json").read_text())
FLOOR_SCHEME = {"coupling.preconditioner": "tangent", "coupling.micro_work": "per-rve", "micro.rves_per_instance": 1}
#: the same, its RVEs read as their ramps leave them until |r|/|f_int| first reaches 5e-2 in a load step
LATE_SETTLING = {**FLOOR_SCHEME, "coupling.settle_from": 5e-2}


def quick_square(tmp_path, name="square", **changes):
    """6.3.1-square-quick with the full scene's rate cap (3e-6) and ``changes`` (section.key: value)."""
    source = THESIS / "6.3.1-square-quick.toml"
    path = tmp_path / f"{name}.toml"
    path.write_text(set_keys(source.read_text(), {"coupling.strain_rate": 3e-6, **changes}, str(source)))
    return path


@pytest.mark.parametrize("scheme", [FLOOR_SCHEME, LATE_SETTLING], ids=["settle-always", "settle-from-5e-2"])
def test_the_floor_scheme_runs_within_2_5_path_floors_on_the_curve_of_the_scheme_before(tmp_path, scheme):
    """With the contact tangent and per-RVE micro work the quick square takes at most 2.5 times the micro
    steps of straining every RVE once along its own path at the cap, and its load stays within 1.5 % of
    the curve the quasi-newton scheme gave before them (stored, tests/data); every load step converges
    (which needs settled RVEs: E_kin / the step's largest <= [micro] tol), with or without settling before."""
    from rvelab.fe2.solver import run_fe2

    out = run_fe2(load_scene(quick_square(tmp_path, **scheme)), tmp_path / "floor.h5",
                  progress=lambda *a: None)
    with h5py.File(out) as h5:
        g = h5["fe2"]
        micro, path, load = g["micro_steps"][()], g["path_floor"][()], g["load"][()]
        assert np.all(g["converged"][()] == 1)
        assert h5.attrs["path_floor_cap"] == 3e-6
    assert micro[1:].sum() / path[1:].sum() <= 2.5
    assert np.allclose(load, BEFORE["load"], rtol=0.015, atol=0)


@pytest.mark.parametrize("ranks", [2])
def test_the_floor_scheme_is_the_same_on_one_and_two_ranks(tmp_path, ranks):
    path = quick_square(tmp_path, **FLOOR_SCHEME, **{"macro.load_steps": 2, "macro.displacement": -0.4})
    results = {}
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "OMPI_"))}
    for n in (1, ranks):
        out = tmp_path / f"ranks{n}.h5"
        cmd = [str(BIN / "rvelab"), "run", str(path), "--out", str(out), "--no-plot"]
        if n > 1:
            cmd = [str(BIN / "mpiexec"), "-n", str(n)] + cmd
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=900, env=env)
        assert proc.returncode == 0, proc.stderr[-2000:]
        with h5py.File(out) as h5:
            results[n] = {k: h5["fe2"][k][()] for k in ("P", "d", "load", "macro_iterations", "micro_steps")}
    for k in results[1]:
        assert np.array_equal(results[1][k], results[ranks][k]), k


@pytest.mark.parametrize("scheme", [FLOOR_SCHEME, LATE_SETTLING], ids=["settle-always", "settle-from-5e-2"])
def test_the_floor_scheme_resumed_inside_a_load_step_is_the_uninterrupted_run(tmp_path, monkeypatch, scheme):
    """A SIGTERM inside load step 2 checkpoints its iteration with the step's contact tangents (and whether
    its RVEs settle yet); the resumed run agrees with the uninterrupted one to the last bit."""
    from test_fe2_in_step import assert_same_rows, signal_after

    from rvelab.fe2.solver import FE2Run, run_fe2
    from rvelab.lifecycle import Interrupted

    path = quick_square(tmp_path, **scheme, **{"macro.load_steps": 3, "macro.displacement": -0.6})
    path.write_text(path.read_text() + "\n[output]\ncheckpoint_iterations = 2\n")
    scene = load_scene(path)
    full = run_fe2(scene, tmp_path / "full.h5", progress=lambda *a: None)
    signal_after(FE2Run, monkeypatch, step=2, iteration=2)
    part = tmp_path / "part.h5"
    with pytest.raises(Interrupted):
        run_fe2(scene, part, progress=lambda *a: None)
    with h5py.File(part) as h5:
        assert h5["checkpoint"]["in_step"]["tangents"].shape == (8, 4, 4)
    monkeypatch.undo()
    run_fe2(scene, part, resume=True, progress=lambda *a: None)
    assert_same_rows(full, part)


def test_a_resting_rve_costs_nothing_and_islands_step_with_the_one_that_moves_most(tmp_path):
    """ramp_each: an RVE whose F does not move is not run (its instance's step count stays), one whose F
    moves gets its own steps; islands of one instance all take the most any of them needs."""
    from rvelab.fe2.comm import SerialComm
    from rvelab.fe2.farm import RVEFarm
    from rvelab.fe2 import microstructure
    from rvelab.fe2.solver import micro_settings
    from rvelab.scene_rve import build_rve

    scene = load_scene(quick_square(tmp_path))
    rve = build_rve(scene)
    micro = micro_settings(scene, float(np.mean(rve.radii)))
    ref = microstructure.jammed_reference(rve, micro, 0.0, tmp_path / "ref", jam_pressure=1e5)
    for per, expect in ((1, [30, 0, 0, 10]), (2, [30, 30, 10, 10])):
        farm = RVEFarm(ref.rve, 4, micro, tmp_path / f"per{per}", SerialComm(), per, prefix="i")
        try:
            farm.set_F(np.tile(np.eye(3), (4, 1, 1)))
            farm.advance(10)
            F = farm.F.copy()
            F[0, 0, 0] -= 3e-5
            F[3, 1, 1] -= 1e-5
            before = {g: r.step for g, r in farm.instances.items()}
            done = farm.ramp_each(F, np.array([30, 0, 0, 10]), 10)
            ran = {g: r.step - before[g] for g, r in farm.instances.items()}
            per_rve = [ran[g] for g, grp in enumerate(farm.groups) for _ in grp]
            assert per_rve == expect and done == sum(expect)
            assert np.array_equal(farm.F, F)
        finally:
            farm.close()
