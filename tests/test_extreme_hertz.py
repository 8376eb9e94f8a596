"""Hertz contacts near the critical time step: the Python check against LAMMPS's own granular contact.

Two spheres (diameter 1, density 1, E = 1e4, nu = 0.3, lj units), one fixed.
rvelab.stability's Hertz formulas are checked against LAMMPS (force at an
overlap, duration of an impact), then a sphere pressed onto the other by a
constant force oscillates about its static overlap: at 0.9 of the critical
step 2/omega the oscillation stays bounded, at 1.1 it grows by orders of
magnitude within a few dozen steps, and check_timestep refuses 1.1 with a
message that names the largest stable step.
"""

import math

import numpy as np
import pytest

from rvelab import stability as st
from rvelab.errors import StabilityError

E, NU, DIAMETER, DENSITY = 1e4, 0.3, 1.0, 1.0
MASS = DENSITY * math.pi / 6 * DIAMETER ** 3
E_EFF = st.effective_modulus(E, NU)
R_EFF = st.effective(0.5, 0.5)
OVERLAP = 0.01


def two_spheres(lmp, dt, z2, push=0.0, speed=0.0):
    lmp.commands_string(f"""
        units lj
        atom_style sphere
        atom_modify map array
        boundary f f f
        comm_modify vel yes
        region box block -30 30 -30 30 -30 30
        create_box 1 box
        create_atoms 1 single 0 0 0
        create_atoms 1 single 0 0 {z2!r}
        set type 1 diameter {DIAMETER} density {DENSITY}
        pair_style granular
        pair_coeff * * hertz/material {E} 0.0 {NU} tangential linear_nohistory 0.0 0.0
        group moving id 2
        fix I moving nve/sphere
        timestep {dt!r}
        neighbor 0.3 bin
        neigh_modify every 1 delay 0
    """)
    if push:
        lmp.command(f"fix push moving addforce 0 0 {-push!r}")
    if speed:
        lmp.command(f"velocity moving set 0 0 {-speed!r}")


def z2(lmp):
    return float(lmp.numpy.extract_atom("x")[1, 2])


def test_hertz_force_matches_lammps(lmp):
    two_spheres(lmp, 1e-4, DIAMETER - OVERLAP)
    lmp.command("run 0 post no")
    fz = lmp.numpy.extract_atom("f")[1, 2]
    assert fz == pytest.approx(st.hertz_force(OVERLAP, E_EFF, R_EFF), rel=1e-12)


def test_hertz_contact_time_matches_lammps(lmp):
    """An impact at speed 1 onto a fixed sphere lasts t_c; the sphere rebounds at the same speed."""
    tc = st.hertz_contact_time(1.0, E_EFF, R_EFF, MASS)  # fixed partner: m* = m
    steps_per_tc = 1000
    two_spheres(lmp, tc / steps_per_tc, DIAMETER + 0.005, speed=1.0)
    lmp.commands_string(f"""
        variable touch equal "z[2] < {DIAMETER}"
        fix A all ave/time 1 {3 * steps_per_tc} {3 * steps_per_tc} v_touch
        run {3 * steps_per_tc} post no
    """)
    in_contact = round(lmp.extract_fix("A", 0, 0) * 3 * steps_per_tc)
    assert abs(in_contact - steps_per_tc) <= 2  # t_c to within two steps of 1/1000
    assert lmp.numpy.extract_atom("v")[1, 2] == pytest.approx(1.0, rel=1e-6)
    # the critical step of that impact is half its duration
    assert st.hertz_critical_timestep(1.0, E_EFF, R_EFF, MASS) / tc == pytest.approx(0.4963, abs=1e-4)


def oscillation_growth(lmp, factor, steps=200):
    """Largest departure from the static overlap over a 1 % initial perturbation."""
    k = st.hertz_stiffness(OVERLAP, E_EFF, R_EFF)
    dt = factor * st.critical_timestep(k, MASS)
    two_spheres(lmp, dt, DIAMETER - 1.01 * OVERLAP, push=st.hertz_force(OVERLAP, E_EFF, R_EFF))
    worst = 0.0
    for step in range(steps):
        lmp.command("run 1 post no")
        worst = max(worst, abs(DIAMETER - z2(lmp) - OVERLAP) / (0.01 * OVERLAP))
        if worst > 1e4:
            break
    return worst, step + 1


def test_below_the_critical_step_is_stable(lmp):
    k = st.hertz_stiffness(OVERLAP, E_EFF, R_EFF)
    dt = 0.9 * st.critical_timestep(k, MASS)
    assert st.check_timestep(dt, k, MASS) == pytest.approx(1.8)
    worst, _ = oscillation_growth(lmp, 0.9)
    assert worst < 1.1  # velocity Verlet keeps the amplitude (a little above 1 from the phase error)


def test_above_the_critical_step_is_flagged_and_blows_up(lmp):
    k = st.hertz_stiffness(OVERLAP, E_EFF, R_EFF)
    dt = 1.1 * st.critical_timestep(k, MASS)
    with pytest.raises(StabilityError, match=r"omega\*dt = 2.2 >= 2.*largest stable time step is"):
        st.check_timestep(dt, k, MASS)
    worst, steps = oscillation_growth(lmp, 1.1)
    assert worst > 1e4 and steps < 60


def test_impact_check_uses_the_contact_time():
    tc = st.hertz_contact_time(2.0, E_EFF, R_EFF, MASS)
    assert st.check_hertz_timestep(0.45 * tc, 2.0, E_EFF, R_EFF, MASS) < 2.0
    with pytest.raises(StabilityError, match="Hertz contact at impact speed 2"):
        st.check_hertz_timestep(0.5 * tc, 2.0, E_EFF, R_EFF, MASS)


def test_hertz_contact_time_constant():
    """t_c = 2.9432 d_max / v (Johnson 11.2), from the integral 2 int_0^1 dx / sqrt(1 - x^2.5)."""
    x = np.linspace(0.0, 1.0, 2_000_001)[:-1]
    integral = 2.0 * np.trapezoid(1.0 / np.sqrt(1.0 - x ** 2.5), x)
    assert st.HERTZ_TIME == pytest.approx(2.9432, abs=1e-4)
    assert integral == pytest.approx(st.HERTZ_TIME, rel=2e-3)  # the endpoint singularity limits the sum
