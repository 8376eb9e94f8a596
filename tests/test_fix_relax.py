"""fix rve/relax: the thesis's central differences with implicit mass-proportional damping (4.52)."""

import numpy as np
import pytest

from rvelab.frame import Frame, RVEInfo


def one_sphere(lmp, tmp_path, alpha, dt=0.01):
    lmp.commands_string(f"""
        units lj
        atom_style sphere
        atom_modify map array
        boundary f f f
        region box block -50 50 -50 50 -50 50
        create_box 1 box
        create_atoms 1 single 0 0 0
        set atom 1 diameter 1.0 density 2.0
        pair_style zero 1.0
        pair_coeff * *
        timestep {dt}
        fix R all rve/relax alpha {alpha}
    """)
    return lmp.numpy.extract_atom("rmass")[0]


@pytest.mark.parametrize("alpha_dt", [0.1, 2.0, 50.0])
def test_constant_force_reaches_the_terminal_velocity_for_any_damping(lmp, tmp_path, alpha_dt):
    dt = 0.01
    m = one_sphere(lmp, tmp_path, alpha_dt / dt, dt)
    lmp.command("fix F all addforce 0.3 -0.2 0.1")
    lmp.command("run 3000 post no")
    v = lmp.numpy.extract_atom("v")[0]
    # fixed point of v <- [(1 - c) v + dt f/m]/(1 + c), c = alpha dt/2: v = f / (alpha m)
    np.testing.assert_allclose(v, np.array([0.3, -0.2, 0.1]) / (alpha_dt / dt * m), rtol=1e-10)


def test_undamped_it_is_the_leapfrog_of_a_harmonic_spring(lmp, tmp_path):
    """alpha = 0: a frame atom on its D spring oscillates at the discrete frequency, amplitude kept."""
    dt, eps = 0.01, 4.0
    m = one_sphere(lmp, tmp_path, 0.0, dt)
    Frame(3, [RVEInfo(1.0, (0.0, 0.0, 0.0), (1, 1))], [1]).write(tmp_path / "one.frame")
    lmp.command(f"fix D all rve/linear frame {tmp_path / 'one.frame'} penalty {eps} rotate free remap no")
    lmp.command("run 0 post no")
    lmp.numpy.extract_atom("x")[0, 0] = 0.5  # displaced from the target
    xs = []
    for _ in range(400):
        lmp.command("run 5 post no")
        xs.append(lmp.numpy.extract_atom("x")[0, 0])
    xs = np.array(xs)
    assert xs.max() == pytest.approx(0.5, rel=2e-3) and xs.min() == pytest.approx(-0.5, rel=2e-3)


def test_damped_rotation_relaxes_to_the_target_orientation(lmp, tmp_path):
    one_sphere(lmp, tmp_path, 0.0, 0.01)
    Frame(3, [RVEInfo(1.0, (0.0, 0.0, 0.0), (1, 1))], [1]).write(tmp_path / "one.frame")
    lmp.command(f"fix D all rve/linear frame {tmp_path / 'one.frame'} penalty 1.0 0.5 rotate fixed remap no")
    lmp.numpy.extract_atom("omega")[0] = [0.0, 30.0, 40.0]  # turns the frame atom by 0.5 rad in one step
    lmp.command("run 1 post no")
    lmp.numpy.extract_atom("omega")[0] = 0.0
    lmp.command("run 0 post no")
    theta0 = lmp.extract_fix("D", 0, 1, 20)
    assert theta0 == pytest.approx(0.5, rel=1e-6)
    lmp.command("fix_modify R alpha 10.0")  # over-damped: relaxation rate eps_c / (alpha I) = 0.48
    lmp.command("run 5000 post no")
    assert lmp.extract_fix("D", 0, 1, 20) < 1e-6 * theta0


def test_bad_alpha_is_refused(lmp, tmp_path):
    one_sphere(lmp, tmp_path, 1.0)
    with pytest.raises(Exception, match=r"Fix R \(rve/relax\): alpha must be >= 0, got -2"):
        lmp.command("fix_modify R alpha -2")


def test_a_relaxation_the_schedule_has_frozen_ends_where_it_can_no_longer_converge(lmp, tmp_path):
    """The thesis's schedule (4.54) makes c = alpha_g dt/2 huge, and (1 - c)/(1 + c) -> -1 keeps the
    velocity's magnitude: a sphere on a D spring freezes at E_kin far above tol E_kin,max. The
    relaxation ends as frozen long before max_steps, and running the schedule on to max_steps
    shows the criterion was indeed out of reach (E_kin falls by less than the bound it used)."""
    import math

    from rvelab.relax import QuasiStatic, thesis_alpha

    dt = 0.01
    one_sphere(lmp, tmp_path, 0.0, dt)
    lmp.command("unfix R")  # QuasiStatic sets up its own
    Frame(3, [RVEInfo(1.0, (0.0, 0.0, 0.0), (1, 1))], [1]).write(tmp_path / "one.frame")
    lmp.command(f"fix D all rve/linear frame {tmp_path / 'one.frame'} penalty 4.0 rotate free remap no")
    p = {"method": "thesis", "criterion": "kinetic", "tol": 1e-8, "alpha_g0": 20.0, "n_r0": 50,
         "alpha_bar": 1.0, "chunk": 50, "max_steps": 20000}
    relax = QuasiStatic(p, dt)
    relax.setup(lmp)
    lmp.command("run 0 post no")
    lmp.numpy.extract_atom("x")[0, 0] = 0.5
    lmp.numpy.extract_atom("v")[0] = [0.0, 3.0, 0.0]
    r = relax.relax(lmp)
    assert r.frozen and not r.converged and r.steps < p["max_steps"] / 10
    assert r.kinetic_energy * math.exp(-relax._decay_left(r.steps)) > p["tol"] * r.kinetic_energy_max
    for n in range(r.steps, p["max_steps"], p["chunk"]):  # the schedule on to its end
        lmp.command(f"fix_modify rvelab_relax alpha {thesis_alpha(n, 20.0, 50, 1.0)!r}")
        lmp.command(f"run {p['chunk']} post no")
    ke = relax.kinetic_energy(lmp)
    assert ke > p["tol"] * r.kinetic_energy_max
    assert ke >= r.kinetic_energy * math.exp(-relax._decay_left(r.steps))  # the bound holds
