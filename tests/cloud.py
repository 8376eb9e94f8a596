"""A few free sphere atoms on a closed polytope, for derivative tests of D, P and S.

The atoms do not interact (pair_style zero), so all forces and torques come
from the fix. ``particles="ellipse"`` makes them 2D ellipses (atom_style
bpm/sphere with semi-axes in d2_ellipse), whose orientation is their own
quaternion rather than one the fix integrates from omega. Vertices of a perturbed octahedron (3D) or pentagon (2D) carry
facets that close around the origin, with the volume and area vectors they
give, so the fixes accept the frame.
"""

import numpy as np

from rvelab.builders.surface import area_vectors, enclosed_volume
from rvelab.frame import Frame, RVEInfo

F_GENERAL = np.array([[1.04, 0.13, -0.05], [-0.08, 0.97, 0.11], [0.06, -0.09, 1.02]])


def planar(f, dim):
    f = np.array(f, dtype=float)
    if dim == 2:
        f[2, :] = f[:, 2] = 0.0
        f[2, 2] = 1.0
    return f


def fstring(f):
    return " ".join(repr(float(v)) for v in np.asarray(f).ravel())


def polytope(dim, rng):
    """Vertices and outward facets (0-based) of a perturbed octahedron or pentagon."""
    if dim == 2:
        t = 2 * np.pi * np.arange(5) / 5
        x = np.stack([2.5 * np.cos(t), 2.5 * np.sin(t), np.zeros(5)], axis=1)
        x[:, :2] += rng.uniform(-0.3, 0.3, size=(5, 2))
        return x, np.array([[i, (i + 1) % 5] for i in range(5)])
    x = np.concatenate([np.eye(3), -np.eye(3)]) * 2.5 + rng.uniform(-0.3, 0.3, size=(6, 3))
    facets = []
    for sx in (0, 3):
        for sy in (1, 4):
            for sz in (2, 5):
                a, b, c = sx, sy, sz
                if np.dot(np.cross(x[b] - x[a], x[c] - x[a]), x[a] + x[b] + x[c]) < 0:
                    b, c = c, b
                facets.append([a, b, c])
    return x, np.array(facets)


def create(lmp, tmp_path, dim, fix, seed=3, links=None, particles="sphere"):
    """Create the atoms, a frame file with links, facets and area vectors, and the fix.

    ``fix`` is the fix command after ``fix ID all`` with ``{frame}`` and ``{F}``
    placeholders. The atoms stay where they are (remap no), away from what F
    asks, and frame orientations are turned away from each other.
    """
    ellipses = particles == "ellipse"
    rng = np.random.default_rng(seed)
    x, facets = polytope(dim, rng)
    n = len(x)
    z = "-0.5 0.5" if dim == 2 else "-6 6"
    lmp.commands_string(f"""
        units lj
        dimension {dim}
        atom_style {'bpm/sphere' if ellipses else 'sphere'}
        atom_modify map array sort 0 0.0
        boundary f f {'p' if dim == 2 else 'f'}
        region box block -6 6 -6 6 {z}
        create_box 1 box
        pair_style zero 1.0
        pair_coeff * *
    """)
    for p in x:
        lmp.command("create_atoms 1 single " + " ".join(repr(float(c)) for c in p))
    for i in range(n):
        lmp.command(f"set atom {i + 1} diameter {rng.uniform(0.8, 1.2)!r} density {rng.uniform(1.5, 2.5)!r}")
    spins = rng.normal(size=(n, 3))  # drawn as before, so the later draws (spins) stay the same
    if ellipses:
        lmp.command("fix E all property/atom d2_ellipse 2 ghost yes")
        radius = lmp.numpy.extract_atom("radius")
        for i in range(n):
            a = float(radius[i])
            lmp.command(f"set atom {i + 1} d2_ellipse[1] {a!r} d2_ellipse[2] {a / (1.3 + 0.4 * i)!r} "
                        f"quat 0 0 1 {float(30.0 * i + 10.0 * spins[i, 0])!r}")
    # a frame consistent with its facets, as the fixes require (doc/frame_file.md)
    area = area_vectors(x, facets)
    volume = enclosed_volume(x, facets, dim)
    if links is None:
        links = [[1, 2], [1, 3], [4, 5]] if dim == 2 else [[1, 2], [1, 3], [1, 5], [4, 6]]
    origin = (0.3, -0.2, 0.0 if dim == 2 else 0.1)
    frame = Frame(dim, [RVEInfo(volume, origin, (1, n))], np.arange(1, n + 1), area=area,
                  links=links, facets=facets + 1)
    path = tmp_path / "cloud.frame"
    frame.write(path)
    lmp.command("fix C all " + fix.format(frame=path, F=fstring(planar(F_GENERAL, dim)))
                + " links any")  # the cloud's links join arbitrary pairs: no periodic translates
    omega = lmp.numpy.extract_atom("omega")
    w = rng.normal(size=(n, 3)) * 40.0
    if dim == 2:
        w[:, :2] = 0.0
    if ellipses:  # the particles themselves turn
        for i in range(n):
            turn(lmp, i, w[i] / np.linalg.norm(w[i]), np.linalg.norm(w[i]) * lmp.extract_global("dt"))
    omega[:] = w
    lmp.command("run 1 post no")
    omega[:] = 0.0
    lmp.command("run 0 post no")
    return n, frame


def energy(lmp):
    return lmp.extract_fix("C", 0, 0)


def turn(lmp, i, axis, angle):
    """Rotate atom i's tracked orientation by angle about axis: the particle's own
    quaternion where it has one, else one step at constant omega."""
    quat = lmp.numpy.extract_atom("quat")
    if quat is not None:
        axis = np.asarray(axis, float) / np.linalg.norm(axis)
        dq = np.concatenate([[np.cos(0.5 * angle)], np.sin(0.5 * angle) * axis])
        quat[i] = quat_mul(dq, np.array(quat[i]))
        lmp.command("run 0 post no")
        return
    dt = lmp.extract_global("dt")
    omega = lmp.numpy.extract_atom("omega")
    omega[i] = np.asarray(axis) * angle / dt
    lmp.command("run 1 post no")
    omega[i] = 0.0


def fd_forces(lmp, n, dim, h=1e-6):
    """Central differences -dE/dx of the fix energy."""
    x = lmp.numpy.extract_atom("x")
    fd = np.zeros((n, 3))
    for i in range(n):
        for c in range(dim):
            x0 = x[i, c]
            x[i, c] = x0 + h
            lmp.command("run 0 post no")
            ep = energy(lmp)
            x[i, c] = x0 - h
            lmp.command("run 0 post no")
            em = energy(lmp)
            x[i, c] = x0
            fd[i, c] = -(ep - em) / (2 * h)
    lmp.command("run 0 post no")
    return fd


def fd_torques(lmp, n, dim, h=1e-5):
    """Central differences -dE/dphi of the fix energy about each axis."""
    axes = [np.array([0.0, 0.0, 1.0])] if dim == 2 else list(np.eye(3))
    fd = np.zeros((n, 3))
    for i in range(n):
        for axis in axes:
            turn(lmp, i, axis, h)
            ep = energy(lmp)
            turn(lmp, i, axis, -2 * h)
            em = energy(lmp)
            turn(lmp, i, axis, h)
            fd[i] += -(ep - em) / (2 * h) * axis
    lmp.command("run 0 post no")
    return fd


def quat_mul(a, b):
    """Hamilton product a b of quaternions (w, x, y, z)."""
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])
