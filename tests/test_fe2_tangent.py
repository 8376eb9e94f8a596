"""The contact tangent of a relaxed FE² RVE (rvelab.fe2.tangent) against central differences of its P̄."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from rvelab.scene import load_scene
from rvelab.scene_text import set_keys

THESIS = Path(__file__).resolve().parents[1] / "inputs" / "scenes" / "thesis"


@pytest.fixture(scope="module")
def jammed(tmp_path_factory):
    """The square specimen's 60-disc RVE with the thesis's law, jammed to 1e4, and its micro settings."""
    from rvelab.fe2 import microstructure
    from rvelab.fe2.solver import micro_settings
    from rvelab.scene_rve import build_rve

    work = tmp_path_factory.mktemp("tangent")
    source = THESIS / "6.3.1-square-1e4.toml"
    path = work / "scene.toml"
    path.write_text(set_keys(source.read_text(), {"build.particles": 60}, str(source)))
    scene = load_scene(path)
    rve = build_rve(scene)
    micro = micro_settings(scene, float(np.mean(rve.radii)))
    ref = microstructure.jammed_reference(rve, micro, 0.0, work / "ref", jam_pressure=scene["micro"]["jam_pressure"])
    return ref, micro, work


def central_differences(ref, micro, work, h, prefix):
    """(C from the contact network at rest, dP̄/dF̄ by central differences ±h): nine RVEs relaxed at F = 1
    (a new instance has no contact history yet), the contact tangent read, then eight of them relaxed
    again under F = 1 ± h in each component."""
    from rvelab.fe2 import tangent
    from rvelab.fe2.comm import SerialComm
    from rvelab.fe2.farm import RVEFarm

    tight = replace(micro, tol=1e-14, max_steps=20000, chunk=200)
    farm = RVEFarm(ref.rve, 9, tight, work, SerialComm(), 9, prefix=prefix)
    try:
        farm.set_F(np.tile(np.eye(3), (9, 1, 1)))
        farm.relax()
        C = farm.contact_tangents()
        farm.set_F(tangent.central_difference_F(h))
        farm.relax()
        P = farm.first_piola()
    finally:
        farm.close()
    return C, tangent.central_difference(P, h)


@pytest.fixture(scope="module")
def at_rest(jammed):
    ref, micro, work = jammed
    return central_differences(ref, micro, work, 1e-6, "at-rest")


def test_the_condensed_contact_tangent_is_the_central_difference_of_the_stress_at_rest(at_rest):
    """Jammed and at rest (no contact slides under a 1e-6 strain), the tangent from the contact network
    with every grain's motion condensed out, the penalty links included, is dP̄/dF̄ to 1e-4; the nine
    RVEs are copies, so every one has the same tangent."""
    C, fd = at_rest
    assert np.allclose(C, C[0], rtol=1e-8, atol=0)  # up to the round-off of the islands' offsets
    err = np.abs(C[0] - fd).max() / np.abs(fd).max()
    assert err < 1e-4, (err, C[0], fd)
    assert abs(fd[0, 1] - fd[1, 0]) > 0.1 * abs(fd[0, 1])  # the remap makes it unsymmetric, and the tangent sees it


def test_what_the_tangent_needs_to_be_right(jammed, at_rest):
    """Left out, the remap's lost tangential displacement puts the tangent 5-20 % off; the affine-only
    tangent (every grain follows F̄, YADE's) is at least 1.5 times too stiff in compression and 4 times in
    shear: the grains' non-affine motion is most of a granular RVE's compliance."""
    from rvelab.fe2 import tangent
    from rvelab.fe2.comm import SerialComm
    from rvelab.fe2.farm import RVEFarm

    ref, micro, work = jammed
    _, fd = at_rest
    farm = RVEFarm(ref.rve, 1, replace(micro, tol=1e-14, max_steps=20000, chunk=200), work, SerialComm(), 1,
                   prefix="one")
    try:
        farm.set_F(np.eye(3)[None])
        farm.relax()
        [(contacts, x)], eps = farm.contact_state(0)
    finally:
        farm.close()
    K, G = tangent.stiffness(x, contacts, micro.law, remap=False)
    without = tangent.penalty_tangent(K, G, farm.links, farm.link_vectors, farm.volume, *eps)
    off = np.abs(without - fd).max() / np.abs(fd).max()
    assert 0.05 < off < 0.2, off
    affine = tangent.affine_tangent(x, contacts, micro.law, farm.volume)
    assert affine[0, 0] > 1.5 * fd[0, 0] and affine[3, 3] > 1.5 * fd[3, 3]
    assert affine[1, 1] > 4 * fd[1, 1]


def test_a_sliding_contact_keeps_only_its_normal_stiffness_and_follows_the_cone():
    """Two discs in contact, B on the cone: its tangential force changes by ± mu df_n, no k_t; sticking,
    by k_t along t. Checked on the stiffness of the pair against the law's own increments."""
    from rvelab.fe2 import tangent

    law = tangent.ContactLaw(kn=1e8, kt=5e7, mu=0.5)
    x = np.array([[0.0, 0.0], [1.9, 0.0]])  # radii 1: overlap 0.1
    for ft, sliding in ((1e5, False), (0.5 * 1e7, True)):
        c = tangent.Contacts(a=np.array([0]), b=np.array([1]), normal=np.array([[1.0, 0.0]]), fn=np.array([1e7]),
                             ft=np.array([ft]), point=np.array([[0.95, 0.0]]))
        assert tangent.sliding(c, law)[0] == sliding
        K, G = tangent.stiffness(x, c, law, geometric=False)
        approach = np.zeros(6)
        approach[3] = -1e-6  # B towards A: f_n on B grows by kn 1e-6
        df = -K @ approach
        assert df[3] == pytest.approx(law.kn * 1e-6)  # along n on B
        assert df[4] == pytest.approx(law.mu * law.kn * 1e-6 if sliding else 0.0)
        shear = np.zeros(6)
        shear[4] = 1e-6  # B along t
        assert (-K @ shear)[4] == pytest.approx(0.0 if sliding else -law.kt * 1e-6)


def test_the_macro_stiffness_of_the_tangents_is_the_derivative_of_the_internal_force():
    """For P = C : (F - 1) with a different unsymmetric C at every sampling point, f_int is linear in d and
    K d = f_int(d) (P1 and P2)."""
    from rvelab.fe2.mesh import MacroMesh
    from rvelab.fe2.problems import rectangle
    from rvelab.fe2.tangent_stiffness import tangent_stiffness

    rng = np.random.default_rng(3)
    for element in ("P1", "P2"):
        mesh = MacroMesh(rectangle(1.5, 1.0, 3, 2), element)
        C = rng.standard_normal((mesh.npoints, 4, 4))
        d = 1e-3 * rng.standard_normal(mesh.ndofs)
        F = mesh.deformation_gradients(d)
        P = np.zeros_like(F)
        P[:, :2, :2] = np.einsum("qab,qb->qa", C, (F[:, :2, :2] - np.eye(2)).reshape(-1, 4)).reshape(-1, 2, 2)
        K = tangent_stiffness(mesh, C)
        np.testing.assert_allclose(K @ d, mesh.internal_force(P), rtol=1e-10, atol=1e-12 * np.abs(K @ d).max())


def test_a_regularised_stressless_rve_keeps_its_element_invertible():
    """A P2 patch pressed on its top edge, one element's three RVEs stressless (C = 0): unregularised K is
    singular (the element's boundary midside node has no stiffness); regularised, the predictor K dd = f
    keeps every element's det F > 0 and moves that element no more than 100 times the others' strain."""
    from scipy.sparse.linalg import spsolve

    from rvelab.fe2.mesh import MacroMesh
    from rvelab.fe2.problems import rectangle
    from rvelab.fe2.tangent_stiffness import isotropic_tangent, regularised, tangent_stiffness

    mesh = MacroMesh(rectangle(2.0, 2.0, 2, 2), "P2")
    lam, mu = 1e7, 1e7
    C = np.tile(isotropic_tangent(lam, mu), (mesh.npoints, 1, 1))
    left = int(np.argmin(mesh.mesh.p[0, mesh.mesh.t].mean(axis=0)))  # an element on the free left side
    points = np.arange(left * mesh.per_element, (left + 1) * mesh.per_element)
    C[points] = 0.0
    bottom = np.concatenate([mesh.dofs_where(lambda x: x[1] < 1e-9, c) for c in (0, 1)])
    top = mesh.dofs_where(lambda x: x[1] > 2.0 - 1e-9, 1)
    free = np.setdiff1d(np.arange(mesh.ndofs), bottom)
    f = np.zeros(mesh.ndofs)
    f[top] = -1e5
    plain = np.asarray(tangent_stiffness(mesh, C).tocsc()[free][:, free].todense())
    assert np.linalg.matrix_rank(plain) < len(free)
    K = tangent_stiffness(mesh, regularised(C, lam, mu)).tocsc()[free][:, free]
    d = np.zeros(mesh.ndofs)
    d[free] = spsolve(K, f[free])
    F = mesh.deformation_gradients(d)[:, :2, :2]
    assert np.all(np.linalg.det(F) > 0)
    strain = np.abs(F - np.eye(2)).reshape(len(F), -1).max(axis=1)
    others = np.setdiff1d(np.arange(mesh.npoints), points)
    assert strain[points].max() < 100 * strain[others].max()


def test_an_iteration_that_would_fold_an_element_is_shortened_to_keep_half_its_area():
    """area_safe_scale: a move that inverts one element is cut by halving until every sampling point keeps
    at least KEEP_AREA of its det F; a small move is taken whole."""
    from rvelab.fe2.macro_update import KEEP_AREA, area_safe_scale
    from rvelab.fe2.mesh import MacroMesh
    from rvelab.fe2.problems import rectangle

    mesh = MacroMesh(rectangle(2.0, 2.0, 2, 2), "P2")
    rng = np.random.default_rng(5)
    d0 = 1e-3 * rng.standard_normal(mesh.ndofs)
    det = lambda d: np.linalg.det(mesh.deformation_gradients(d)[:, :2, :2])  # noqa: E731
    small = d0 + 1e-3 * rng.standard_normal(mesh.ndofs)
    assert area_safe_scale(mesh, d0, small) == 1.0
    fold = d0.copy()
    top = mesh.dofs_where(lambda x: x[1] > 2.0 - 1e-9, 1)
    fold[top] -= 5.0  # the top pressed through the bottom: every element upside down
    assert np.any(det(fold) < 0)
    scale = area_safe_scale(mesh, d0, fold)
    assert 0 < scale < 1
    assert np.all(det(d0 + scale * (fold - d0)) >= KEEP_AREA * det(d0))
    assert np.any(det(d0 + 2 * scale * (fold - d0)) < KEEP_AREA * det(d0))  # the longest that keeps it
