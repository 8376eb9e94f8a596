"""The tangent dP̄/dF̄ of a relaxed periodic RVE from its contact network, free motion condensed out.

The contacts of a relaxed granular RVE are springs: a contact between grains
A and B at the contact point c, with normal n (from A to B) and tangent
t = e3 × n, resists the relative displacement of the grains' material points
at c,

    Δ = u_B + θ_B e3 × r_B − u_A − θ_A e3 × r_A,   r_A = c − x_A, r_B = c − x_B,

with the normal stiffness k_n along n and the tangential one k_t along t.
The normal measure is geometric (the overlap sees every displacement). The
tangential spring counts slip from the grains' velocities (v_t Δt, 4.24),
and every change of F̄ maps the grains affinely without velocities (the
thesis's remap of each increment), so that spring never sees the affine part
of the tangential displacement: its measure is t · (Δ − dF̄ (x_B − x_A)).
Left out, the tangent is 14 % off on a jammed 60-disc RVE. A sliding contact
(its tangential force on the Coulomb cone) keeps only the hardening part of
its tangential stiffness, k_t h / (k_t + h) (none without hardening), and its
tangential force follows the normal one, df_t = ± μ df_n; an open contact is
not in the list. The normal force adds the geometric
stiffness of a central force, −(f_n / ℓ) t tᵀ on the relative translation
(ℓ = |x_B − x_A|).

Under the periodic constraint (``fix rve/periodic``) linked frame grains m, p
keep x_p − x_m = F̄ (X_p − X_m) and equal rotations, and the frame's support
forces give the stress. With the penalty (the thesis's method; the FE² farm's,
with ε_f chosen at ω Δt = 0.5, as stiff as a contact) every link is a spring,
½ ε_f |du_p − du_m − dF̄ ΔX|² and ½ ε_c (dθ_p − dθ_m)², whose force is the
support force, so V₀ dP̄ = −ε_f Σ_links dr ⊗ ΔX. With ``enforce exact`` each
connected group of linked grains is one body that only translates,
x_p = F̄ X_p + w_g, with one rotation. Either way the free motion (every grain
under the penalty, the bodies under exact enforcement) is eliminated by the
equilibrium of the relaxed state (a pseudo-inverse: the rigid translation,
rattlers and grains free to spin carry no force from F̄), which gives

    dP̄ = C : dF̄

in the plane-strain P̄-F̄ form the macro solver uses (rows and columns 11,
12, 21, 22), with V₀ the RVE's reference area. With the remap's lost
tangential displacement C is not symmetric. The affine-only tangent (YADE's
FEMxDEM: every grain follows F̄ and the springs see all of it) leaves out the
elimination, which is what softens a granular RVE.

Written for 2D discs and ellipses (three degrees of freedom per grain, the
contact rows of ``pair rve/ellipse``) with the thesis's law under ``measure
depth`` (P = c_p δ); ``measure area`` (a stiffness that depends on the
overlap) and 3D (three rotations per grain, two tangents per contact) are
not built.
"""

from dataclasses import dataclass

import numpy as np

#: a contact slides when |f_t| reaches this fraction of its Coulomb bound
SLIDING = 1.0 - 1e-9


@dataclass
class Contacts:
    """The contacts of one RVE: grain indices (0-based in the RVE), normals, forces and contact points."""

    a: np.ndarray  # (m,) grain A (the normal points from A to B)
    b: np.ndarray  # (m,) grain B
    normal: np.ndarray  # (m, 2)
    fn: np.ndarray  # (m,) normal force on B along n (>= 0)
    ft: np.ndarray  # (m,) tangential force on B along t = e3 x n
    point: np.ndarray  # (m, 2) contact point


@dataclass(frozen=True)
class ContactLaw:
    """The stiffnesses and the Coulomb bound of the thesis's law (``pair rve/ellipse``, ``measure depth``)."""

    kn: float  # c_p, normal stiffness (force/length)
    kt: float  # c_t, tangential stiffness (force/length)
    mu: float  # tan of the friction angle
    hardening: float = 0.0  # h: the cone grows by h per unit slip


def sliding(contacts, law):
    """Which contacts sit on their Coulomb cone, |f_t| >= mu f_n (to round-off; with hardening the cone
    has grown, so a contact is taken as sliding from the same bound: a conservative stiffness)."""
    return np.abs(contacts.ft) >= SLIDING * law.mu * contacts.fn


def stiffness(x, contacts, law, geometric=True, remap=True):
    """The grains' stiffness and its coupling to F̄, for positions ``x`` (N, 2).

    Returns (K, G): K (3N, 3N) over every grain's (u_x, u_y, θ), so that the
    forces change by −K du; G (3N, 4) the forces' change per dF̄ (11, 12, 21,
    22) at fixed grains, through the tangential springs that lose the affine
    part of their displacement (``remap``, module doc): df = −K du + G dF̄.
    """
    n_dof = 3 * len(x)
    K, G = np.zeros((n_dof, n_dof)), np.zeros((n_dof, 4))
    slide = sliding(contacts, law)
    h = law.hardening
    slide_kt = law.kt * h / (law.kt + h) if h > 0 else 0.0
    for c in range(len(contacts.a)):
        A, B = int(contacts.a[c]), int(contacts.b[c])
        n = contacts.normal[c]
        t = np.array([-n[1], n[0]])
        ra, rb = contacts.point[c] - x[A], contacts.point[c] - x[B]
        d = x[B] - x[A]
        dofs = np.array([3 * A, 3 * A + 1, 3 * A + 2, 3 * B, 3 * B + 1, 3 * B + 2])

        def row(e):  # d(e . Δ) / d(dofs)
            return np.array([-e[0], -e[1], -(e[1] * ra[0] - e[0] * ra[1]), e[0], e[1], e[1] * rb[0] - e[0] * rb[1]])

        bn, bt = row(n), row(t)
        kt = slide_kt if slide[c] else law.kt
        k = law.kn * np.outer(bn, bn) + kt * np.outer(bt, bt)
        if slide[c]:  # on the cone the tangential force follows the normal one: df_t = ± mu df_n
            k += np.sign(contacts.ft[c]) * law.mu * law.kn * np.outer(bt, bn)
        if remap and kt:  # the spring's measure t . (Δ − dF d): its force changes by kt bt (t ⊗ d) : dF
            G[dofs] += kt * np.outer(bt, np.outer(t, d).ravel())
        if geometric:
            g = np.array([-t[0], -t[1], 0.0, t[0], t[1], 0.0])
            k -= contacts.fn[c] / np.linalg.norm(d) * np.outer(g, g)
        K[np.ix_(dofs, dofs)] += k
    return K, G


def link_springs(natoms, links, dX, eps_f, eps_c):
    """The penalty links as springs over the grains and F̄.

    Returns (H, S): H (3N + 4, 3N + 4) the links' stiffness over (u_x, u_y, θ) of every grain and dF̄
    (11, 12, 21, 22); S (4, 3N + 4) the support stress V₀ dP̄ per (du, dF̄), −ε_f Σ dr ⊗ ΔX.
    ``links`` (L, 2) 0-based (minus, plus) pairs, ``dX`` (L, 2) their reference vectors X_p − X_m.
    """
    n = 3 * natoms
    H, S = np.zeros((n + 4, n + 4)), np.zeros((4, n + 4))
    for (m, p), d in zip(np.asarray(links, dtype=int).reshape(-1, 2), np.asarray(dX).reshape(-1, 2)):
        for i in range(2):  # r_i = du_p,i − du_m,i − dF_iJ dX_J
            b = np.zeros(n + 4)
            b[3 * p + i], b[3 * m + i] = 1.0, -1.0
            b[n + 2 * i:n + 2 * i + 2] = -d
            H += eps_f * np.outer(b, b)
            for J in range(2):
                S[2 * i + J] -= eps_f * d[J] * b
        if eps_c:
            b = np.zeros(n + 4)
            b[3 * p + 2], b[3 * m + 2] = 1.0, -1.0
            H += eps_c * np.outer(b, b)
    return H, S


def penalty_tangent(K, G, links, dX, volume, eps_f, eps_c=0.0):
    """C (4, 4) of an RVE whose links are penalty springs (module doc): every grain's motion eliminated.

    Parameters
    ----------
    K, G : the contacts' stiffness and its coupling to F̄ (:func:`stiffness`)
    links, dX : 0-based (minus, plus) links and their reference vectors X_p − X_m
    volume : the RVE's reference area V₀
    eps_f, eps_c : the penalties of the links' positions and rotations
    """
    n = K.shape[0]
    H, S = link_springs(n // 3, links, dX, eps_f, eps_c)
    R = H[:n, n:] - G  # the grains' force change −R per dF̄ at fixed positions
    du = -np.linalg.pinv(K + H[:n, :n], rcond=1e-12) @ R
    return (S[:, n:] + S[:, :n] @ du) / volume


def bodies(natoms, links):
    """The body of every grain: the linked groups (union-find over the 0-based ``links``), every other
    grain alone; returns (body index per grain (N,), number of bodies)."""
    parent = np.arange(natoms)

    def root(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for a, b in np.asarray(links, dtype=int).reshape(-1, 2):
        ra, rb = root(a), root(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    _, body = np.unique([root(a) for a in range(natoms)], return_inverse=True)
    return body, int(body.max()) + 1


def exact_tangent(K, G, X, links, volume, frame):
    """C (4, 4) of an RVE under ``enforce exact``: each linked group one translating body, the bodies eliminated.

    The support forces give the stress, V₀ dP̄ = Aᵀ (K du − G dF̄), and the bodies' equilibrium
    Tᵀ (K du − G dF̄) = 0 with du = A dF̄ + T dw fixes dw.

    Parameters
    ----------
    K, G : the contacts' stiffness and its coupling to F̄ (:func:`stiffness`)
    X : (N, 2) reference positions (those of the frame enter: x_p = F̄ X_p + w)
    links : (L, 2) 0-based periodic links of frame grains
    volume : the RVE's reference area V₀
    frame : (N,) bool, the frame grains
    """
    natoms = len(X)
    body, nbodies = bodies(natoms, links)
    T = np.zeros((3 * natoms, 3 * nbodies))
    for a in range(natoms):
        T[3 * a:3 * a + 3, 3 * body[a]:3 * body[a] + 3] = np.eye(3)
    A = affine_map(X, frame)
    R = K @ A - G  # the forces' change per dF̄ with the bodies held
    KT = K @ T
    dw = -np.linalg.pinv(T.T @ KT, rcond=1e-10) @ (T.T @ R)
    return A.T @ (R + KT @ dw) / volume


def affine_tangent(x, contacts, law, volume):
    """The affine-only tangent (4, 4): every grain follows F̄ and the springs see all of it (no remap),
    (1/V₀) Σ [k_n (n ⊗ d)(n ⊗ d) + k_t (t ⊗ d)(t ⊗ d)] over the contacts, sliding ones without k_t."""
    K, _ = stiffness(x, contacts, law, geometric=False, remap=False)
    A = affine_map(x, np.ones(len(x), dtype=bool))
    return A.T @ K @ A / volume


def affine_map(X, frame):
    """A (3N, 4): the displacement of the ``frame`` grains under dF̄ (11, 12, 21, 22), dx_p = dF̄ X_p."""
    A = np.zeros((3 * len(X), 4))
    for p in np.flatnonzero(frame):
        A[3 * p, 0:2] = X[p]  # dx = dF11 X + dF12 Y
        A[3 * p + 1, 2:4] = X[p]  # dy = dF21 X + dF22 Y
    return A


#: the components of F̄ in the order of C's rows and columns
COMPONENTS = ((0, 0), (0, 1), (1, 0), (1, 1))


def central_difference_F(h):
    """(9, 3, 3): F = 1, then F = 1 + h and 1 − h in each of :data:`COMPONENTS`, for checking a tangent."""
    F = np.tile(np.eye(3), (9, 1, 1))
    for c, (i, j) in enumerate(COMPONENTS):
        F[1 + 2 * c, i, j] += h
        F[2 + 2 * c, i, j] -= h
    return F


def central_difference(P, h):
    """dP̄/dF̄ (4, 4) by central differences from the stresses P (9, 3, 3) under :func:`central_difference_F`."""
    return np.stack([(P[1 + 2 * c] - P[2 + 2 * c])[:2, :2].ravel() / (2 * h) for c in range(4)], axis=1)
