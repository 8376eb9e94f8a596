"""``enforce exact``: D, P and S imposed by projection, without a penalty (fix_rve_exact.cpp).

Each check would fail if the projection or its reaction were wrong: the
constraint residual is round-off after MD and minimisation, the support
stress is LAMMPS's own virial, S's multiplier is the derivative of the
relaxed energy, exact P is the limit of the penalty P, the degrees of
freedom it removes are those the temperature loses.
"""

import numpy as np
import pytest

import rvelab
from rvelab.builders.granular import granular_rve, periodic_packing
from rvelab.outputs import OLAMBDA, ORESID, OPK1, OVOL, fix_vector
from systems import fcc_box_frame, lj_cube
from test_coupled_stress import LJ_FCC_A
from test_linear_stress import F_COMPRESS_SHEAR, pair_virial

STYLES = {"D": "rve/linear", "P": "rve/periodic", "S": "rve/traction"}


def fstr(f):
    return " ".join(repr(float(v)) for v in np.asarray(f).ravel())


def crystal(lmp, tmp_path, kind, f, options="enforce exact", style="atomic"):
    """The relaxed 3-cell LJ fcc cluster as reference, under the constraint at F."""
    lj_cube(lmp, cells=3, style=style)
    lmp.command("minimize 0 1e-12 10000 100000")
    frame, _ = fcc_box_frame(lmp, tmp_path / "rve.frame", LJ_FCC_A)
    lmp.command(f"fix C all {STYLES[kind]} frame {tmp_path / 'rve.frame'} F {fstr(f)} {options}")
    return frame


def minimized(lmp, ftol=1e-11):
    """Iterations of a minimisation to ftol (dmax small enough for the strained cluster)."""
    s0 = lmp.extract_global("ntimestep")
    lmp.commands_string(f"""
        min_modify dmax 0.05
        minimize 0 {ftol!r} 20000 200000
    """)
    return lmp.extract_global("ntimestep") - s0


def outputs(lmp):
    return fix_vector(lmp, "C", OLAMBDA + 9)


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_relaxed_crystal_meets_the_constraint_to_round_off_and_its_stress_is_the_virial(lmp, tmp_path, kind):
    crystal(lmp, tmp_path, kind, F_COMPRESS_SHEAR)
    iterations = minimized(lmp)
    out = outputs(lmp)
    # D, P: largest |x - target| in lattice constants; S: |G| / |V|
    residual = out[ORESID] / (LJ_FCC_A if kind != "S" else 1.0)
    assert residual < 1e-12
    assert out[21] == 0.0  # no penalty energy
    sigma = out[:9].reshape(3, 3)
    reference = -pair_virial(lmp) / out[OVOL]
    assert np.abs(sigma - reference.T).max() / np.abs(reference).max() < 1e-8
    assert sigma[0, 0] < 0
    assert iterations < 1000  # converged, not stopped at the iteration limit


def test_exact_S_multiplier_is_the_first_piola_stress(lmp, tmp_path):
    """At rest a_q = Lambda A_q, so P = sum a (x) F^-1 x / |V| is Lambda (thesis 3.15)."""
    crystal(lmp, tmp_path, "S", F_COMPRESS_SHEAR)
    minimized(lmp)
    out = outputs(lmp)
    lam, p = out[OLAMBDA:OLAMBDA + 9], out[OPK1:OPK1 + 9]
    assert np.abs(lam).max() > 1.0  # a loaded RVE
    assert np.abs(p - lam).max() < 1e-10 * np.abs(lam).max()


def relaxed_energy(tmp_path, f):
    lmp = rvelab.lammps_instance()
    try:
        frame = crystal(lmp, tmp_path, "S", f)
        minimized(lmp, ftol=1e-12)
        return lmp.get_thermo("pe") * lmp.get_natoms(), frame.rves[0].volume, outputs(lmp)
    finally:
        lmp.close()


def test_exact_S_multiplier_is_the_derivative_of_the_relaxed_energy(tmp_path):
    """Lambda = dW/dF, W the relaxed energy per reference volume, by central differences in F."""
    _, vol, out = relaxed_energy(tmp_path, F_COMPRESS_SHEAR)
    lam = out[OLAMBDA:OLAMBDA + 9].reshape(3, 3)
    h = 1e-4
    for i, j in [(0, 0), (0, 1), (1, 2), (2, 2)]:
        dF = np.zeros((3, 3))
        dF[i, j] = h
        e_plus, _, _ = relaxed_energy(tmp_path, F_COMPRESS_SHEAR + dF)
        e_minus, _, _ = relaxed_energy(tmp_path, F_COMPRESS_SHEAR - dF)
        dw = (e_plus - e_minus) / (2 * h * vol)
        assert dw == pytest.approx(lam[i, j], abs=1e-5 * np.abs(lam).max())


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_discs_meet_the_constraint_to_round_off_in_relaxation_and_minimisation(tmp_path_factory, kind):
    """2D discs with rotations, fix rve/relax (the thesis's damped leapfrog) then CG."""
    out = tmp_path_factory.mktemp("discs")
    granular_rve(periodic_packing(60, (0.8, 1.2), 0.84, dimension=2, seed=3, compress_steps=3000)).write(out)
    lmp = rvelab.lammps_instance()
    try:
        lmp.commands_string(f"""
            units lj
            dimension 2
            atom_style sphere
            atom_modify map array
            boundary s s p
            comm_modify vel yes
            read_data {out / 'rve.data'}
            pair_style granular
            pair_coeff * * hertz/material 1e4 0.3 0.3 tangential mindlin NULL 1.0 0.5 damping tsuji
            neighbor 0.2 bin
            timestep 2e-3
            fix C all {STYLES[kind]} frame {out / 'rve.frame'} F 0.97 0.02 0 0 1.0 0 0 0 1 enforce exact
            fix R all rve/relax alpha 2.0
            fix 2d all enforce2d
            run 2000 post no
        """)
        size = 10.0  # the packing's radii are about 1; residuals far below 1e-12 of its size
        after_md = outputs(lmp)
        assert after_md[ORESID] < 1e-12 * size and after_md[20] < 1e-12  # and the orientations
        lmp.command("minimize 0 1e-10 2000 20000")
        assert outputs(lmp)[ORESID] < 1e-12 * size
    finally:
        lmp.close()


def test_exact_P_is_the_stiff_limit_of_the_penalty_P(lmp_factory, tmp_path):
    """sigma(eps) = sigma_inf + c / eps + O(1/eps^2): Richardson on eps, 2 eps, 4 eps meets exact P."""
    def sigma(options):
        lmp = lmp_factory()
        crystal(lmp, tmp_path, "P", F_COMPRESS_SHEAR, options)
        lmp.command("fix_modify C energy yes")
        minimized(lmp, ftol=1e-12)
        s = outputs(lmp)[:9].copy()
        lmp.close()
        return s

    eps = 400.0
    s1, s2, s4 = (sigma(f"penalty {eps * m!r}") for m in (1, 2, 4))
    exact = sigma("enforce exact")
    r12, r24 = 2 * s2 - s1, 2 * s4 - s2  # first-order Richardson extrapolations
    scale = np.abs(exact).max()
    extrapolation_error = np.abs(r24 - r12).max()
    assert np.abs(s1 - exact).max() > 10 * extrapolation_error  # the penalty's own error is far larger
    assert np.abs(r24 - exact).max() <= 2 * extrapolation_error + 1e-9 * scale


def test_temperature_loses_the_degrees_of_freedom_the_constraint_removes(lmp, tmp_path):
    """dof = 3N - 3 - 3 (frame atoms) under exact D: 2 KE / T gives it back."""
    frame = crystal(lmp, tmp_path, "D", np.eye(3))
    lmp.commands_string("""
        velocity all create 0.3 4811 mom yes
        fix I all nve
        run 10 post no
    """)
    ke = lmp.get_thermo("ke") * lmp.get_natoms()  # thermo normalises by the atom count
    temp = lmp.get_thermo("temp")
    n = lmp.get_natoms()
    assert 2 * ke / temp == pytest.approx(3 * n - 3 - 3 * len(frame.tags), rel=1e-10)


def test_an_integrator_defined_before_the_exact_fix_is_refused(lmp, tmp_path):
    lj_cube(lmp, cells=3)
    fcc_box_frame(lmp, tmp_path / "rve.frame", LJ_FCC_A)
    lmp.commands_string(f"""
        fix I all nve
        fix C all rve/periodic frame {tmp_path / 'rve.frame'} enforce exact
    """)
    with pytest.raises(Exception, match=r"fix I \(nve\) integrates.*define fix C before fix I"):
        lmp.command("run 0 post no")


def test_a_penalty_with_enforce_exact_is_refused(lmp, tmp_path):
    lj_cube(lmp, cells=3)
    fcc_box_frame(lmp, tmp_path / "rve.frame", LJ_FCC_A)
    with pytest.raises(Exception, match="enforce exact.*drop the keyword penalty"):
        lmp.command(f"fix C all rve/traction frame {tmp_path / 'rve.frame'} penalty 10 enforce exact")


def test_exact_S_runs_at_the_crystals_time_step_where_a_penalty_as_tight_needs_a_smaller_one(lmp_factory, tmp_path):
    """Penalty S holds |G| / |V| = |Lambda| / (eps |V|): to hold it to 1e-6 at the measured
    multiplier its penalty must be so stiff that the guard refuses the crystal's dt = 0.005;
    exact S runs there to rest, at round-off residual, at the stress the minimiser finds."""
    dt = 0.005
    lmp = lmp_factory()
    crystal(lmp, tmp_path, "S", F_COMPRESS_SHEAR)
    lmp.commands_string(f"""
        timestep {dt}
        fix R all rve/relax alpha 1.0
        run 8000 post no
    """)
    out = outputs(lmp)
    assert out[ORESID] < 1e-12 and lmp.get_thermo("ke") < 1e-12
    lam = out[OLAMBDA:OLAMBDA + 9].copy()
    minimized(lmp)
    assert np.abs(outputs(lmp)[OLAMBDA:OLAMBDA + 9] - lam).max() < 1e-8 * np.abs(lam).max()

    eps = float(np.abs(lam).max() / (1e-6 * out[OVOL]))
    stiff = lmp_factory()
    crystal(stiff, tmp_path, "S", F_COMPRESS_SHEAR, f"penalty {eps!r}")
    stiff.commands_string(f"""
        timestep {dt}
        fix R all rve/relax alpha 1.0
    """)
    with pytest.raises(Exception, match="penalty unstable for timestep 0.005"):
        stiff.command("run 10 post no")


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_ellipses_meet_the_constraint_and_hold_their_orientations_exactly(tmp_path_factory, kind):
    """2D ellipses (their own quaternions) under a ramped F with frictional contacts: positions
    and, under D and P, the frame orientations are exact after every chunk."""
    import ellipse_md
    from rvelab.builders.ellipses import ellipse_packing

    out = tmp_path_factory.mktemp("ellipses")
    granular_rve(ellipse_packing(40, (0.4, 1.0), (1.2, 2.5), 0.84, seed=3, compress_steps=8000,
                                 relax_steps=4000)).write(out)
    lmp = rvelab.lammps_instance()
    try:
        ellipse_md.setup(lmp, out, kind, "exact")
        moved = 0.0
        for _ in range(4):
            lmp.command("run 100 post no")
            o = fix_vector(lmp, "D", OLAMBDA + 9)
            assert o[ORESID] < 1e-12 * 10.0 and o[20] < 1e-12
            moved = max(moved, np.abs(o[:9]).max())
        assert moved > 0.0  # the RVE is loaded and moving
    finally:
        lmp.close()


def scene_text(run, extra=""):
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "inputs/scenes/granular-2d-quick.toml").read_text()
    return text.replace('run = ["D", "P", "S"]', f'run = {run}\nenforce = "exact"\n{extra}')


def test_a_scene_under_exact_constraints_keeps_the_bounds_at_round_off_residual(tmp_path):
    import h5py

    from rvelab.driver import run_scene
    from rvelab.scene import counted_once, load_scene

    path = tmp_path / "exact.toml"
    path.write_text(scene_text('["D", "P", "S"]'))
    scene = load_scene(path)
    assert not counted_once(scene)  # S runs: all three see the same interactions
    with h5py.File(run_scene(scene, tmp_path / "exact.h5", progress=lambda line: None)) as h5:
        s = {c: h5[c]["sigma"][:] for c in "DPS"}
        for c in "DPS":
            assert np.all(h5[c]["residual"][:] < 1e-12 * 10.0), c  # radii about 1
            assert np.all(h5[c]["penalty_energy"][:] == 0.0)
    d, p, t = (np.abs(s[c][1:, 0, 0]) for c in "DPS")
    assert np.all(d >= p) and np.all(p >= t) and d[-1] > 0


def test_exact_D_and_P_scene_counts_the_duplicated_contacts_once(tmp_path):
    from rvelab.scene import counted_once, load_scene
    from rvelab.scene_rve import prepare_rve, scene_rve

    path = tmp_path / "once.toml"
    path.write_text(scene_text('["D", "P"]'))
    scene = load_scene(path)
    assert counted_once(scene)
    data, frame, _ = prepare_rve(scene, tmp_path, resume=False)
    rve = scene_rve(scene, "P", data, frame, tmp_path)
    try:
        groups = rve.lmp.available_ids("group")
        assert "rvelab_copies_1" in groups and "rvelab_copies_2" in groups
        # the + copies of each axis hold no pair among themselves in the neighbour lists
        rve.command(["compute pairs all property/local patom1 patom2 cutoff radius", "run 0 post no"])
        from lammps import LMP_STYLE_LOCAL, LMP_TYPE_ARRAY

        ids = np.array(rve.lmp.numpy.extract_compute("pairs", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY)).reshape(-1, 2)
        for a in (1, 2):
            line = next(ln for ln in (tmp_path / "counted_once.lammps").read_text().splitlines()
                        if ln.startswith(f"group rvelab_copies_{a} "))
            copies = set(map(int, line.split()[3:]))
            assert len(copies) > 2
            assert not any(int(i) in copies and int(j) in copies for i, j in ids)
    finally:
        rve.close()


@pytest.mark.parametrize("style", ["sd", "hftn", "fire", "quickmin"])
@pytest.mark.parametrize("kind", ["P", "S"])
def test_other_minimisers_relax_under_exact_constraints(lmp, tmp_path, kind, style):
    """Line search without CG, and the damped-dynamics minimisers (their velocities projected too)."""
    crystal(lmp, tmp_path, kind, F_COMPRESS_SHEAR)
    lmp.commands_string(f"""
        min_style {style}
        timestep 0.005
        min_modify dmax 0.05
        minimize 0 1e-8 50000 500000
    """)
    out = outputs(lmp)
    assert out[ORESID] / (LJ_FCC_A if kind == "P" else 1.0) < 1e-12
    reference = -pair_virial(lmp) / out[OVOL]
    assert np.abs(out[:9].reshape(3, 3) - reference.T).max() / np.abs(reference).max() < 1e-6


def test_a_result_file_from_before_enforce_existed_resumes_under_the_penalty(tmp_path):
    """Its scene ran the penalty: resumed as enforce = "penalty", refused under today's default."""
    from rvelab.errors import SetupError
    from rvelab.resume_check import check_resume
    from rvelab.scene import load_scene

    old_text = scene_text('["D", "P", "S"]').replace('enforce = "exact"\n', "")
    attrs = {"scene": old_text}  # no enforce_default: written before the key existed
    penalty = tmp_path / "penalty.toml"
    penalty.write_text(old_text.replace('run = ["D", "P", "S"]', 'run = ["D", "P", "S"]\nenforce = "penalty"'))
    assert check_resume(load_scene(penalty), attrs, rows=2) == []
    today = tmp_path / "today.toml"
    today.write_text(old_text)
    with pytest.raises(SetupError, match=r"\[constraints\] enforce: 'penalty' in the file, 'exact' now"):
        check_resume(load_scene(today), attrs, rows=2)
    # a file written today records its default, and the same scene text resumes
    assert check_resume(load_scene(today), {"scene": old_text, "enforce_default": "exact"}, rows=2) == []
