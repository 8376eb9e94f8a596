"""The shadow energy of velocity Verlet: what LAMMPS's ``fix nve`` conserves to O(Δt⁴).

Velocity Verlet (kick, drift, kick, sampled after the second kick) conserves
exactly, up to exponentially small terms, a modified Hamiltonian whose first
correction is (backward error analysis; Hairer, Lubich & Wanner, *Geometric
Numerical Integration*, ch. IX)

    H̃ = E + Δt² ( v·U''·v / 12 − f·M⁻¹f / 24 ) + O(Δt⁴).

The total energy E itself fluctuates by O(Δt²) about H̃, and the mean of that
fluctuation depends on the state (how hot, how stiff): a slow change of state
shifts E's mean without any energy entering the system. H̃ removes this
bounded part, so its trend over a finite run is the drift itself, with a
fluctuation O(Δt⁴) instead of O(Δt²) (Engle, Skeel & Drees, J. Comput. Phys.
206, 432 (2005), use the same idea to monitor drift).

Under a linear constraint imposed by M-orthogonal projection (the frame
fixes' ``enforce exact``), Verlet on the constrained system is Verlet in the
coordinates of the constraint's affine subspace: the same formula holds with
the projected forces LAMMPS leaves in ``f`` after ``post_force`` and the
velocities, which are tangent to that subspace.

v·U''·v is the second derivative of the potential energy along v, taken as a
central difference of the forces at x ± εv (two ``run 0``); the positions and
forces are restored afterwards. Deliberate limits: translational degrees of
freedom only (exact for central potentials, whose torques vanish), and pair
styles without history (a ``run 0`` at displaced positions would update a
granular contact history); the instance needs an atom map (``atom_modify map
array``) to gather and scatter the atoms by ID.
"""

import numpy as np

from rvelab.engine import gather_by_id, scatter_by_id


def _masses(lmp):
    if lmp.extract_atom("rmass") is not None:
        return gather_by_id(lmp, "rmass")
    types = gather_by_id(lmp, "type", integer=True)
    mass = lmp.numpy.extract_atom("mass")  # per type, index 0 unused
    return np.asarray(mass)[types]


def _forces_at(lmp, x):
    scatter_by_id(lmp, "x", x)
    lmp.command("run 0 post no")
    return gather_by_id(lmp, "f", 3)


def verlet_shadow_energy(lmp, energy, dt, eps=1e-4):
    """H̃ of the current state of ``lmp``, given its total energy ``energy`` (any extra
    terms, e.g. rotational kinetic energy that stays constant, pass through unchanged).

    ``dt`` is the time step of the run; ``eps`` the finite-difference step along the
    velocities (in time units: the positions move by eps·v). Collective on all ranks."""
    if not dt > 0 or not eps > 0:
        raise ValueError(f"verlet_shadow_energy: dt and eps must be > 0, got dt = {dt}, eps = {eps}")
    if not lmp.extract_global("map_style"):
        raise ValueError("verlet_shadow_energy: the LAMMPS instance has no atom map, which gathering and "
                         "scattering the atoms by ID needs; add 'atom_modify map array' (or 'map hash') "
                         "before the box is created")
    x, v, f = gather_by_id(lmp, "x", 3), gather_by_id(lmp, "v", 3), gather_by_id(lmp, "f", 3)
    m = _masses(lmp)
    f_plus = _forces_at(lmp, x + eps * v)
    f_minus = _forces_at(lmp, x - eps * v)
    # back at x: forces and the fixes' outputs (an rve fix's support forces and stress) are those
    # of the state again, not of x - eps v, for a caller that reads them before its next run
    _forces_at(lmp, x)
    v_hess_v = -np.sum((f_plus - f_minus) * v) / (2.0 * eps)
    f_minv_f = np.sum(f * f / m[:, None])
    return energy + dt * dt * (v_hess_v / 12.0 - f_minv_f / 24.0)
