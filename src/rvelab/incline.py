"""The thesis's first ellipse example (5.2.1, Boxes 3-4): one grain dropped onto an inclined plane.

An ellipse held by friction comes to rest with its long axis not parallel to
the plane; a disc of the same area rolls away. :func:`drop_on_incline` runs
it with the plugin's ``pair_style`` law on a ``fix rve/ellipse/wall`` plane
through the origin and ``fix rve/relax`` (the thesis's integrator with its
global damping alpha_g), and reports where the grain ends up and how far it
creeps once at rest.
"""

import math
import time
from dataclasses import asdict, dataclass

import numpy as np

#: Boxes 3 and 4 (the grain's size is not given: a = 20, b = 10 is our choice)
THESIS = {"slope": 25.0, "friction_angle": 30.0, "normal_stiffness": 1e8, "tangential_stiffness": 1e8,
          "hardening": 1e4, "density": 100.0, "contact_damping": 1e-3, "alpha_g": 1.0, "timestep": 0.01,
          "gravity": 9.81}


@dataclass
class InclineResult:
    """Where the grain is after ``settle`` steps and how far it creeps in the ``creep`` steps after."""

    semi_axes: tuple
    angle_to_plane: float  # degrees, of the a axis against the plane, in (-90, 90]
    travel: float  # along the plane, downhill negative, from the drop point
    creep_per_1e4_steps: float  # |displacement along the plane| per 1e4 steps at rest, over b
    speed: float  # at the end
    contact: bool  # on the plane at the end
    wall_seconds: float

    def as_dict(self):
        return asdict(self)


def drop_on_incline(a, b, *, tilt=30.0, settle=20000, creep=10000, measure="area", **params):
    """Drop an ellipse (semi-axes a >= b; a disc if a == b) from rest just above the plane.

    ``tilt``: the long axis's initial angle to the plane (degrees). ``params``
    override :data:`THESIS`.
    """
    from rvelab.engine import commands, lammps_instance

    a, b = float(a), float(b)
    p = {k: float(v) for k, v in dict(THESIS, **params).items()}
    s = math.radians(p["slope"])
    normal = (-math.sin(s), math.cos(s))  # the plane's free side
    along = np.array([math.cos(s), math.sin(s)])  # uphill
    theta = s + math.radians(tilt)
    c, sn = math.cos(theta), math.sin(theta)
    sxx, sxy, syy = a * a * c * c + b * b * sn * sn, (a * a - b * b) * c * sn, a * a * sn * sn + b * b * c * c
    h = math.sqrt(normal[0] ** 2 * sxx + 2 * normal[0] * normal[1] * sxy + normal[1] ** 2 * syy)
    x0 = [float(c) * (h + 0.05 * b) for c in normal]  # a gap of 0.05 b
    reach = 2.0 * (settle + creep) * p["timestep"] * math.sqrt(p["gravity"] * a) + 10 * a  # a rolling disc's way
    law = (f"{p['normal_stiffness']!r} {p['tangential_stiffness']!r} {p['friction_angle']!r} {p['hardening']!r} "
           f"{p['contact_damping']!r} measure {measure}")
    lmp = lammps_instance()
    try:
        commands(lmp, f"""
            dimension 2
            units lj
            atom_style bpm/sphere
            boundary f f p
            region box block {-reach!r} {reach!r} {-reach!r} {reach!r} -0.5 0.5
            create_box 1 box
            fix rvelab_ellipse all property/atom d2_ellipse 2 ghost yes
            create_atoms 1 single {x0[0]!r} {x0[1]!r} 0
            set atom 1 diameter {2 * a!r} d2_ellipse[1] {a!r} d2_ellipse[2] {b!r} quat 0 0 1 {math.degrees(theta)!r}
            set atom 1 mass {p['density'] * math.pi * a * b!r}
            comm_modify vel yes
            pair_style zero {2 * a!r}
            pair_coeff * *
            fix W all rve/ellipse/wall {law} plane 0 0 {normal[0]!r} {normal[1]!r}
            fix G all gravity {p['gravity']!r} vector 0 -1 0
            fix R all rve/relax alpha {p['alpha_g']!r}
            fix 2d all enforce2d
            timestep {p['timestep']!r}
        """, "drop_on_incline")
        start = time.perf_counter()
        lmp.command(f"run {int(settle)}")
        x1 = np.array(lmp.numpy.extract_atom("x")[0, :2])
        lmp.command(f"run {int(creep)}")
        wall = time.perf_counter() - start
        x2 = np.array(lmp.numpy.extract_atom("x")[0, :2])
        q = np.array(lmp.numpy.extract_atom("quat")[0])
        v = np.array(lmp.numpy.extract_atom("v")[0, :2])
        contact = lmp.extract_fix("W", 0, 1, 0) > 0
    finally:
        lmp.close()
    angle = math.degrees(2.0 * math.atan2(q[3], q[0])) - p["slope"]
    angle = (angle + 90.0) % 180.0 - 90.0  # an ellipse turned by 180 degrees is the same
    return InclineResult(semi_axes=(a, b), angle_to_plane=angle, travel=float((x2 - np.array(x0)) @ along),
                         creep_per_1e4_steps=float(abs((x2 - x1) @ along)) / b * 1e4 / creep,
                         speed=float(np.linalg.norm(v)), contact=bool(contact), wall_seconds=wall)
