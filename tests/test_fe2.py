"""FE²: the macro assembly against independent references, the patch test, MPI, resume, the square specimen."""

import json
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from rvelab.errors import SetupError
from rvelab.scene import load_scene

SCENES = Path(__file__).resolve().parents[1] / "inputs" / "scenes"
BIN = Path(sys.executable).parent


def small_mesh(element, nx=3, ny=2):
    from rvelab.fe2.mesh import MacroMesh
    from rvelab.fe2.problems import rectangle

    return MacroMesh(rectangle(1.5, 1.0, nx, ny), element)


# -- the macro scale alone ------------------------------------------------------------------

def neo_hooke(F, lam=2.0, mu=1.0):
    """Plane-strain compressible neo-Hooke: psi and its first Piola-Kirchhoff stress."""
    C = np.einsum("qki,qkj->qij", F, F)
    J = np.linalg.det(F)
    psi = 0.5 * mu * (np.trace(C, axis1=1, axis2=2) - 3) - mu * np.log(J) + 0.5 * lam * np.log(J) ** 2
    Finv_T = np.transpose(np.linalg.inv(F), (0, 2, 1))
    P = mu * (F - Finv_T) + lam * np.log(J)[:, None, None] * Finv_T
    return psi, P


@pytest.mark.parametrize("element", ["P1", "P2"])
def test_internal_force_is_the_gradient_of_the_stored_energy(element):
    mesh = small_mesh(element)
    rng = np.random.default_rng(1)
    d = 0.05 * rng.standard_normal(mesh.ndofs)
    energy = lambda u: float(np.dot(mesh.weights, neo_hooke(mesh.deformation_gradients(u))[0]))  # noqa: E731
    fint = mesh.internal_force(neo_hooke(mesh.deformation_gradients(d))[1])
    h = 1e-6
    for a in rng.choice(mesh.ndofs, 8, replace=False):
        e = np.zeros(mesh.ndofs)
        e[a] = h
        fd = (energy(d + e) - energy(d - e)) / (2 * h)
        assert abs(fd - fint[a]) < 1e-6 * max(1.0, abs(fint[a]))


@pytest.mark.parametrize("element", ["P1", "P2"])
def test_affine_field_gives_its_F_and_uniform_stress_only_boundary_forces(element):
    mesh = small_mesh(element)
    F = np.array([[1.02, 0.03, 0], [-0.01, 0.97, 0], [0, 0, 1]])
    Fq = mesh.deformation_gradients(mesh.affine(F))
    assert np.abs(Fq - F).max() < 1e-14
    P = np.broadcast_to(np.array([[3.0, 0.5, 0], [0.7, -2.0, 0], [0, 0, 0]]), (mesh.npoints, 3, 3))
    f = mesh.internal_force(P)
    x = mesh.positions
    interior = (x[0] > 1e-9) & (x[0] < 1.5 - 1e-9) & (x[1] > 1e-9) & (x[1] < 1 - 1e-9)
    assert np.abs(f[interior]).max() < 1e-13
    top = mesh.dofs_where(lambda x: np.isclose(x[1], 1.0), 0)
    assert np.isclose(f[top].sum(), P[0, 0, 1] * 1.5)  # traction P N on the top, N = e_y, times its length


@pytest.mark.parametrize("element, stressless, zero_modes", [("P1", [], 3), ("P2", [], 3), ("P2", [0], 6)])
def test_a_stressless_sampling_point_leaves_zero_energy_modes_in_its_p2_element(element, stressless, zero_modes):
    """The thesis's rules sample a triangle's strain just often enough: P2's three points x three strain
    components against 12 dofs less 3 rigid modes. A point whose RVE carries no stress (doc/fe2.md,
    6.3.1-square-1e4's load step 11) leaves three more modes without energy in its element."""
    from skfem import MeshTri

    from rvelab.fe2.mesh import MacroMesh

    mesh = MacroMesh(MeshTri(np.array([[0.0, 1.0, 0.2], [0.0, 0.1, 0.9]]), np.array([[0], [1], [2]])), element)
    B = np.stack([mesh.deformation_gradients(e)[:, :2, :2] - np.eye(2) for e in np.eye(mesh.ndofs)], axis=-1)
    B = 0.5 * (B + np.swapaxes(B, 1, 2))  # small strain per dof (npoints, 2, 2, ndofs)
    lam, mu = 2.0, 1.0
    K = np.zeros((mesh.ndofs, mesh.ndofs))
    for q in set(range(mesh.npoints)) - set(stressless):
        e = B[q].reshape(4, -1)
        sigma = (2 * mu * B[q] + lam * np.einsum("iia->a", B[q])[None, None, :] * np.eye(2)[:, :, None]).reshape(4, -1)
        K += mesh.weights[q] * e.T @ sigma
    w = np.linalg.eigvalsh(K)
    assert int((w < 1e-10 * w.max()).sum()) == zero_modes


def test_hrz_masses_are_positive_sum_to_the_mass_and_follow_the_consistent_diagonal():
    for element in ("P1", "P2"):
        mesh = small_mesh(element)
        m = mesh.lumped_mass(2.5)
        assert m.min() > 0
        assert np.isclose(m.sum() / 2, 2.5 * 1.5 * 1.0)
    # one P2 triangle: HRZ gives corners 1/19 and midsides 16/57 of the element mass
    from skfem import MeshTri

    from rvelab.fe2.mesh import MacroMesh

    one = MacroMesh(MeshTri(np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), np.array([[0], [1], [2]])), "P2")
    m = one.lumped_mass(1.0)[one.basis.nodal_dofs[0]]
    mid = one.lumped_mass(1.0)[one.basis.facet_dofs[0]]
    assert np.allclose(m, 0.5 / 19) and np.allclose(mid, 0.5 * 16 / 57)


@pytest.mark.parametrize("damping", ["underwood", "thesis"])
def test_dynamic_relaxation_converges_to_the_direct_linear_elastic_solution(damping):
    """A linear elastic material relaxed dynamically equals scikit-fem's direct solve."""
    from skfem import BilinearForm, condense, solve
    from skfem.helpers import ddot, eye, sym_grad, trace

    from rvelab.fe2.dynamic_relaxation import DynamicRelaxation, StableStep

    lam, mu = 3.0, 1.5
    mesh = small_mesh("P2", 4, 3)
    bottom = np.concatenate([mesh.dofs_where(lambda x: np.isclose(x[1], 0), c) for c in (0, 1)])
    top = mesh.dofs_where(lambda x: np.isclose(x[1], 1), 1)
    fixed = np.concatenate([bottom, top])
    values = np.concatenate([np.zeros(len(bottom)), np.full(len(top), -0.01)])
    fext = mesh.boundary_load(lambda x: np.isclose(x[0], 1.5), lambda x, n: -0.02 * n)

    K = BilinearForm(lambda u, v, w: ddot(2 * mu * sym_grad(u) + lam * eye(trace(sym_grad(u)), 2),
                                          sym_grad(v))).assemble(mesh.basis)
    x = np.zeros(mesh.ndofs)
    x[fixed] = values
    direct = solve(*condense(K, fext, x=x, D=fixed))

    def stress(F):
        H = F[:, :2, :2] - np.eye(2)
        eps = 0.5 * (H + np.transpose(H, (0, 2, 1)))
        P = np.zeros_like(F)
        P[:, :2, :2] = 2 * mu * eps + lam * np.trace(eps, axis1=1, axis2=2)[:, None, None] * np.eye(2)
        return P

    mass = mesh.lumped_mass(1.0)
    free = np.setdiff1d(np.arange(mesh.ndofs), fixed)
    stable = StableStep(mesh, mass, free)
    stable.modulus = np.sqrt((lam + 2 * mu) ** 2 + lam ** 2)
    dr = DynamicRelaxation(mass, free, alpha0=2.0, dt_max=1.0, damping=damping, stable=stable)
    s = dr.initial_state(mesh.ndofs)
    s.d[fixed] = values
    error = []
    for it in range(20000):
        r = fext - mesh.internal_force(stress(mesh.deformation_gradients(s.d)))
        dr.update(s, r)
        error.append(np.abs(s.d - direct).max() / np.abs(direct).max())
        if error[-1] < 1e-9:
            break
    # Underwood's local-stiffness estimate converges to round-off within a few hundred
    # iterations; (6.17) as printed lets the damping fade with the residual and creeps
    tol, within = {"underwood": (1e-9, 2000), "thesis": (1e-4, 20000)}[damping]
    assert min(error[:within]) < tol, (damping, it, error[-1])


# -- the coupled problem ----------------------------------------------------------------------

def test_patch_test_every_sampling_point_gives_the_single_rve_stress(tmp_path):
    from rvelab.fe2.comm import SerialComm
    from rvelab.fe2.farm import RVEFarm
    from rvelab.fe2.microstructure import load
    from rvelab.fe2.scene import micro_steps
    from rvelab.fe2.solver import micro_settings, run_fe2

    scene = load_scene(SCENES / "fe2-patch.toml")
    out = run_fe2(scene, tmp_path / "patch.h5", progress=lambda *a: None)
    with h5py.File(out) as h5:
        g = h5["fe2"]
        F, P, iterations = g["F"][-1], g["P"][-1], int(g["macro_iterations"][-1])
        assert g["converged"][-1] == 1
    target = np.eye(3)
    target[:2, :2] = np.reshape(scene["macro"]["F"], (2, 2))
    assert np.abs(F - target).max() < 1e-12  # the mesh stays on the homogeneous deformation

    # one RVE, the same history: relaxed at F = 1, then the macro iterations' micro steps at F
    ref = load(out.with_suffix(".work"))
    single = RVEFarm(ref.rve, 1, micro_settings(scene, float(np.mean(ref.rve.radii))), tmp_path, SerialComm(), 1,
                     prefix="single")
    try:
        single.set_F(np.eye(3)[None])
        single.relax()
        single.restart_blobs()  # the run's checkpoint after load step 0 (the next run starts with a setup)
        single.set_F(F[:1])
        for _ in range(iterations):
            single.advance(micro_steps(scene))
        P1 = single.first_piola()[0]
    finally:
        single.close()
    rel = np.abs(P - P1).max(axis=(1, 2)) / np.abs(P1).max()
    assert rel.max() < 1e-10, rel
    assert np.abs(P1 - ref.P0).max() > 1e-3 * np.abs(ref.P0).max()  # the deformation did change the stress


def square_scene(tmp_path, load_steps=4, scheme="staggered", **micro):
    text = (SCENES / "fe2-square-quick.toml").read_text()
    text = text.replace("load_steps = 20", f"load_steps = {load_steps}").replace(
        "displacement = -0.2", f"displacement = {-0.01 * load_steps}")
    if scheme != "staggered":
        text = text.replace('scheme = "staggered"\nmicro_steps = 10', f'scheme = "{scheme}"')
    for key, value in micro.items():
        text = text.replace("[micro]\n", f"[micro]\n{key} = {value}\n")
    path = tmp_path / "square.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("scheme", ["staggered", "quasi-newton"])
def test_serial_and_two_ranks_give_the_same_result(tmp_path, scheme):
    path = square_scene(tmp_path, load_steps=2, scheme=scheme, rves_per_instance=4)
    results = {}
    for n in (1, 2):
        out = tmp_path / f"ranks{n}.h5"
        cmd = [str(BIN / "rvelab"), "run", str(path), "--out", str(out), "--no-plot"]
        if n > 1:
            cmd = [str(BIN / "mpiexec"), "-n", str(n)] + cmd
        env = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "OMPI_"))}
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
        assert proc.returncode == 0, proc.stderr[-2000:]
        with h5py.File(out) as h5:
            assert h5.attrs["ranks"] == n
            results[n] = {k: h5["fe2"][k][()] for k in ("P", "d", "load", "macro_iterations")}
    for k in results[1]:
        assert np.array_equal(results[1][k], results[2][k]), k


@pytest.mark.parametrize("scheme", ["staggered", "quasi-newton"])
def test_checkpoint_resume_reproduces_the_uninterrupted_run(tmp_path, scheme):
    from rvelab.fe2.solver import run_fe2
    from rvelab.lifecycle import Interrupted

    scene = load_scene(square_scene(tmp_path, load_steps=3, scheme=scheme))
    assert scene["coupling"]["scheme"] == scheme
    full = run_fe2(scene, tmp_path / "full.h5", progress=lambda *a: None)

    def stop_after_step_1(line):
        if "load step 1/" in line:
            raise KeyboardInterrupt

    part = tmp_path / "part.h5"
    with pytest.raises(Interrupted):
        run_fe2(scene, part, progress=stop_after_step_1)
    with h5py.File(part) as h5:
        assert h5["fe2"]["F"].shape[0] == 2 and h5["checkpoint"].attrs["step"] == 1
    run_fe2(scene, part, resume=True, progress=lambda *a: None)
    with h5py.File(full) as a, h5py.File(part) as b:
        assert b["fe2"]["F"].shape[0] == a["fe2"]["F"].shape[0] == 4
        for k in a["fe2"]:  # bit for bit (the rve fixes restore the box's shrink-wrap margin)
            if k not in ("wall_time", "rank_cpu_time"):  # measured times
                assert np.array_equal(a["fe2"][k][()], b["fe2"][k][()], equal_nan=True), k


def test_a_run_that_cannot_go_on_says_why_in_its_file_and_a_resume_clears_it(tmp_path, monkeypatch):
    import rvelab.fe2.solver as solver
    from rvelab.thesis.fe2_relations import FE2Result, fe2_peak

    scene = load_scene(square_scene(tmp_path, load_steps=2))
    real = solver.check_rves_together

    def apart_at_step_1(outside, natoms, max_outside, F, per_element, where):
        if where.endswith("load step 1"):  # as a band RVE would: the real message, a fraction of 0
            real(np.maximum(outside, 1), natoms, 0.0, F, per_element, where)
        real(outside, natoms, max_outside, F, per_element, where)

    monkeypatch.setattr(solver, "check_rves_together", apart_at_step_1)
    out = tmp_path / "stopped.h5"
    with pytest.raises(solver.MacroStop, match="has come apart"):
        solver.run_fe2(scene, out, progress=lambda *a: None)
    with h5py.File(out) as h5:
        assert h5["fe2"]["F"].shape[0] == 2 and "load step 1: the RVE at" in h5.attrs["stopped"]
    r = FE2Result(out)  # the report shows it, naming how far it got
    assert r.partial and not r.complete and r.extent() == "partial run: load steps 0-1 of 2"
    assert fe2_peak([r])[0].holds is None
    monkeypatch.setattr(solver, "check_rves_together", real)
    solver.run_fe2(scene, out, resume=True, progress=lambda *a: None)
    with h5py.File(out) as h5:
        assert h5["fe2"]["F"].shape[0] == 3 and "stopped" not in h5.attrs
    assert FE2Result(out).complete and not FE2Result(out).partial


# Peak loads of the reduced square specimen (fe2-square-quick.toml) for packing seeds 3
# and 4, measured with benchmarks/fe2_schemes.py --seeds 3 4: the seed-to-seed spread is
# the tolerance of this pin.
PEAK_SEED_3, PEAK_SEED_4 = 1279.79, 1133.74


def test_square_specimen_peak_load_within_the_seed_spread(tmp_path):
    from rvelab.fe2.solver import run_fe2

    scene = load_scene(SCENES / "fe2-square-quick.toml")
    out = run_fe2(scene, tmp_path / "square.h5", progress=lambda *a: None)
    with h5py.File(out) as h5:
        g = h5["fe2"]
        load, d = g["load"][()], g["displacement"][()]
        assert np.all(g["converged"][()] == 1)
        assert np.isclose(d[-1], scene["macro"]["displacement"])
    peak = int(np.argmax(load))
    assert 0 < peak < len(load) - 1 and load[-1] < 0.95 * load[peak]  # a peak, then softening
    mean, spread = 0.5 * (PEAK_SEED_3 + PEAK_SEED_4), abs(PEAK_SEED_3 - PEAK_SEED_4)
    assert abs(load[peak] - mean) <= spread


# The nested scheme's load curve on fe2-square-quick.toml's path in 4x smaller load steps
# (benchmarks/fe2_schemes.py --write-reference --refine 4): at the scene's own 20 steps the
# curve still changes by up to 9 % of the peak load when the steps are halved
# (benchmarks/README.md), so the schemes are compared where the step no longer decides.
NESTED_X4 = json.loads((Path(__file__).parent / "data" / "fe2-square-quick-nested-x4.json").read_text())


def test_quasi_newton_follows_the_nested_curve_near_the_floor(tmp_path):
    """The quasi-newton scheme against the thesis's nested one on the refined path: the same load
    curve up to the peak, for far fewer micro steps, within a few floors (rvelab.fe2.floor)."""
    from rvelab.fe2.solver import run_fe2

    scene = load_scene(square_scene(tmp_path, load_steps=20, scheme="quasi-newton"))
    scene["macro"]["load_steps"] *= NESTED_X4["refine"]
    scene["macro"]["pressure_steps"] *= NESTED_X4["refine"]
    scene["coupling"]["measure_floor"] = True
    out = run_fe2(scene, tmp_path / "qn.h5", progress=lambda *a: None)
    with h5py.File(out) as h5:
        g = h5["fe2"]
        load, micro, floor = g["load"][()], g["micro_steps"][()], g["floor_steps"][()]
        assert np.all(g["converged"][()] == 1)
    nested = np.asarray(NESTED_X4["load"])
    assert NESTED_X4["scene"] == "fe2-square-quick.toml" and len(load) == len(nested)
    peak = int(np.argmax(nested))
    dev = np.abs(load - nested) / nested[peak]
    assert dev[:peak + 1].max() <= 0.015, dev
    assert micro.sum() <= 0.6 * NESTED_X4["staggered_micro_steps"], micro.sum()
    assert micro[1:].sum() <= 2.5 * floor[1:].sum()  # the whole path within 2.5 floors


def test_a_strain_rate_cap_gives_the_rves_the_steps_to_follow_each_change_of_F(tmp_path):
    """[coupling] strain_rate: no RVE's F moves faster than the cap per micro step, so a load step's
    micro steps are at least the RVEs times the largest change of any F over the step divided by the
    cap (the changes of the iterations add up to at least the step's)."""
    from rvelab.fe2.scene import micro_steps
    from rvelab.fe2.solver import run_fe2

    scene = load_scene(square_scene(tmp_path, load_steps=2, scheme="quasi-newton"))
    rate = 2e-6
    scene["coupling"]["strain_rate"] = rate
    out = run_fe2(scene, tmp_path / "rate.h5", progress=lambda *a: None)
    with h5py.File(out) as h5:
        g = h5["fe2"]
        F, micro, its = g["F"][()], g["micro_steps"][()], g["macro_iterations"][()]
        path, ratio, per_rve = g["path_floor"][()], g["path_floor_ratio"][()], g["rve_path_floor"][()]
        assert np.all(g["converged"][()] == 1) and h5.attrs["path_floor_cap"] == rate
        assert h5.attrs["path_floor_cap_source"] == "[coupling] strain_rate"
    assert path[0] == 0 and np.isnan(ratio[0])  # load step 0 does not move F
    for k in (1, 2):
        change = np.abs(F[k, :, :2, :2] - F[k - 1, :, :2, :2]).max()
        assert micro[k] >= F.shape[1] * change / rate
        # the path floor: every RVE's own largest change over the step, at the cap
        own = np.abs(F[k] - F[k - 1]).reshape(F.shape[1], -1).max(axis=1) / rate
        np.testing.assert_allclose(per_rve[k], own, rtol=1e-12)
        assert path[k] == pytest.approx(own.sum(), rel=1e-12) and ratio[k] == pytest.approx(micro[k] / own.sum())
        assert micro[k] >= path[k]  # the iterations' changes add up to at least the step's, for every RVE
        assert micro[k] > F.shape[1] * its[k] * micro_steps(scene)  # more than the iterations' 100 steps each


def test_instances_are_balanced_and_a_checkpoint_keeps_its_own_grouping():
    from rvelab.fe2.farm import instance_groups, legacy_groups

    sizes = [len(g) for g in instance_groups(150, 16)]
    assert sizes == [15] * 10  # as few instances as 16 per instance allows, equal shares for the ranks
    assert [len(g) for g in instance_groups(8, 16)] == [8]
    legacy = legacy_groups(150, 16)  # checkpoints written before: nine full instances and the rest
    assert legacy == [16] * 9 + [6]
    groups = instance_groups(150, 16, legacy)
    assert [len(g) for g in groups] == legacy and np.array_equal(np.concatenate(groups), np.arange(150))
    with pytest.raises(SetupError, match="do not add up"):
        instance_groups(150, 16, [16] * 9)


def test_a_collapsed_element_stops_the_run_naming_the_element():
    from rvelab.errors import RVEError
    from rvelab.fe2.solver import check_deformation

    F = np.broadcast_to(np.eye(3), (6, 3, 3)).copy()
    check_deformation(F, 3, "here", min_det=0.01)  # intact: nothing happens
    F[4, :2, :2] = [[0.924, -0.282], [1.694, -0.509]]  # det F = 0.0074
    with pytest.raises(RVEError, match=r"here: .* element 1 \(sampling point 4: det F = 0.007"):
        check_deformation(F, 3, "here", min_det=0.01)


def test_farm_refuses_an_F_under_which_islands_would_touch(tmp_path):
    from rvelab.scene_rve import build_rve
    from rvelab.errors import RVEError
    from rvelab.fe2.comm import SerialComm
    from rvelab.fe2.farm import RVEFarm
    from rvelab.fe2.solver import micro_settings

    scene = load_scene(SCENES / "fe2-patch.toml")
    rve = build_rve(scene)
    farm = RVEFarm(rve, 4, micro_settings(scene, float(np.mean(rve.radii))), tmp_path, SerialComm(), 4)
    try:
        def stretched(s):
            F = np.broadcast_to(np.eye(3), (4, 3, 3)).copy()
            F[:, 0, 0] = s
            return F

        assert 2.0 < farm.room < 3.0  # the documented room: stretches beyond 2 fit
        farm.set_F(stretched(0.99 * farm.room))  # all islands stretched alike, just inside
        with pytest.raises(RVEError, match=r"sampling points 0 and 2 would touch .* up to about"):
            farm.set_F(stretched(1.01 * farm.room))
    finally:
        farm.close()


def test_farm_counts_the_particles_that_left_their_rves_frame(tmp_path):
    from rvelab.scene_rve import build_rve
    from rvelab.errors import RVEError
    from rvelab.fe2.comm import SerialComm
    from rvelab.fe2.farm import FIX, RVEFarm
    from rvelab.fe2.solver import check_rves_together, micro_settings
    from rvelab.library import set_F

    scene = load_scene(SCENES / "fe2-patch.toml")
    rve = build_rve(scene)
    farm = RVEFarm(rve, 3, micro_settings(scene, float(np.mean(rve.radii))), tmp_path, SerialComm(), 3)
    try:
        lmp = farm.instances[0].lmp
        n = farm.natoms
        x = lmp.numpy.extract_atom("x")
        tags = np.asarray(lmp.numpy.extract_atom("id"))[:lmp.extract_setting("nlocal")]
        assert farm.outside().tolist() == [0, 0, 0]
        # island 1 sheared affinely about its centroid: inside its frame box under its F, not under 1
        F = np.broadcast_to(np.eye(3), (3, 3, 3)).copy()
        F[1, 0, 1] = 1.2
        one = np.flatnonzero((tags - 1) // n == 1)
        c = x[one, :2].mean(axis=0)
        x[one, :2] = c + (x[one, :2] - c) @ F[1, :2, :2].T
        assert farm.outside()[1] > 0.1 * n
        set_F(lmp, FIX, F)
        farm.F = F
        assert farm.outside().tolist() == [0, 0, 0]
        # five particles of island 2 put five radii beyond the right side of its frame
        two = np.flatnonzero((tags - 1) // n == 2)
        x[two[n // 2:n // 2 + 5], 0] = x[two, 0].max() + 5 * farm.rmax
        counts = farm.outside()
        assert counts.tolist() == [0, 0, 5]
        check_rves_together(counts, n, 5.5 / n, farm.F, 3, "here")  # within the allowed fraction
        with pytest.raises(RVEError, match=r"here: the RVE at sampling point 2 \(element 0\) has come apart: 5 of"):
            check_rves_together(counts, n, 4.5 / n, farm.F, 3, "here")
    finally:
        farm.close()


def test_rotation_measure_is_the_polar_rotation_and_the_plot_is_written(tmp_path):
    from rvelab.fe2.plot import plot_fe2, rotation_angle
    from rvelab.fe2.solver import run_fe2

    rng = np.random.default_rng(1)
    F = np.tile(np.eye(3), (20, 1, 1))
    F[:, :2, :2] += 0.6 * rng.standard_normal((20, 2, 2))
    F = F[np.linalg.det(F) > 0.05]
    U, _, Vt = np.linalg.svd(F[:, :2, :2])
    R = U @ Vt  # the polar rotation F = R U
    np.testing.assert_allclose(rotation_angle(F), np.arctan2(R[:, 1, 0], R[:, 0, 0]), atol=1e-12)

    out = run_fe2(load_scene(square_scene(tmp_path, load_steps=2)), tmp_path / "sq.h5", progress=lambda *a: None)
    png = plot_fe2(out, tmp_path / "sq.png")
    assert png.stat().st_size > 20_000 and png.read_bytes()[:4] == b"\x89PNG"
    check_xdmf_export(out, tmp_path / "sq-macro.xdmf")


def check_xdmf_export(result, xdmf):
    """The XDMF time series read back with meshio: every load step, the vertex displacements and
    the element means of F, sigma and det F as in the result file."""
    import meshio

    from rvelab.fe2.export import shear_strain, write_xdmf

    assert write_xdmf(result) == xdmf  # the default name: beside the result
    with h5py.File(result) as h5:
        g = h5["fe2"]
        d, F, sigma = g["d"][()], g["F"][()], g["sigma"][()]
        verts, tris = h5["mesh/vertices"][()], h5["mesh/triangles"][()]
    nv, ne = len(verts), len(tris)
    with meshio.xdmf.TimeSeriesReader(str(xdmf)) as reader:
        points, cells = reader.read_points_cells()
        assert np.array_equal(points[:, :2], verts) and np.array_equal(cells[0].data, tris)
        assert reader.num_steps == len(F)
        for k in range(reader.num_steps):
            t, point_data, cell_data = reader.read_data(k)
            assert t == k
            np.testing.assert_allclose(point_data["displacement"][:, 0], d[k][0:2 * nv:2], atol=1e-14)
            np.testing.assert_allclose(point_data["displacement"][:, 1], d[k][1:2 * nv:2], atol=1e-14)
            Fe = F[k].reshape(ne, -1, 3, 3).mean(axis=1)
            np.testing.assert_allclose(cell_data["F"][0].reshape(ne, 3, 3), Fe, atol=1e-14)
            np.testing.assert_allclose(cell_data["sigma"][0].reshape(ne, 3, 3),
                                       sigma[k].reshape(ne, -1, 3, 3).mean(axis=1), rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(cell_data["det_F"][0], np.linalg.det(F[k]).reshape(ne, -1).mean(axis=1),
                                       atol=1e-14)
    # the shear strain of a simple shear by g is |g| sqrt(1 + g^2 / 4) (E12 = g/2, E22 = g^2/2)
    g = 0.3
    assert np.isclose(shear_strain(np.array([[1, g, 0], [0, 1, 0], [0, 0, 1.0]])), g * np.sqrt(1 + g * g / 4))


# -- scene errors ---------------------------------------------------------------------------

@pytest.mark.parametrize("edit, message", [
    (("problem = \"square\"", "problem = \"cube\""), "[macro] problem must be one of patch, square, biaxial"),
    (("dimension = 2", "dimension = 3"), "must be 2D"),
    (("scheme = \"staggered\"", "scheme = \"lazy\""),
     "[coupling] scheme must be one of nested, staggered, quasi-newton"),
    (("[coupling]\n", "[coupling]\nramp_steps = 0\n"), "[coupling] ramp_steps"),
    (("[coupling]\n", "[coupling]\nstrain_rate = -1e-5\n"), "[coupling] strain_rate (the largest change of "
     "an RVE's F per micro step; 0: micro_steps alone) must be >= 0, got -1e-05"),
    (("[coupling]\n", "[coupling]\nstrain_rate = 1e-5\n"), "[coupling] strain_rate caps how fast the "
     "quasi-newton scheme moves an RVE's F; the staggered scheme moves it by micro_steps alone"),
    (("[macro]\n", "[macro]\nresidual_tol = 2\n"), "[macro] residual_tol"),
    (("[micro]\n", "[micro]\nmax_outside = 0\n"), "[micro] max_outside (the fraction of an RVE's particles "
     "that may lie outside its frame box) must be in (0, 1], got 0"),
    (("element", "element"), None),
])
def test_fe2_scene_errors_name_the_key_and_the_allowed_values(tmp_path, edit, message):
    text = (SCENES / "fe2-square-quick.toml").read_text().replace(*edit)
    path = tmp_path / "bad.toml"
    path.write_text(text)
    if message is None:
        assert load_scene(path).kind == "fe2"
        return
    with pytest.raises(SetupError) as err:
        load_scene(path)
    assert message in str(err.value) and str(path) in str(err.value)
