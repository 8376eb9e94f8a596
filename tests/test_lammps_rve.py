"""The public RVE object: outputs by name and cached per state, stability limits as data, restarts, K RVEs."""

import re

import numpy as np
import pytest

from rvelab import LammpsRVE
from rvelab.build import fcc_cube, islands
from rvelab.errors import SetupError, StabilityError

A = (4 / 0.9) ** (1 / 3)  # fcc lattice constant at LJ number density 0.9
LJ = ["pair_style lj/cut 2.5", "pair_coeff * * 1.0 1.0"]
DT = 0.005


def lj_rve(tmp_path, kind, count=1, **kw):
    rve = fcc_cube(3, A, mass=1.0)
    if count > 1:
        rve = islands(rve, count, 3.5)
    rve.write(tmp_path / f"cube{count}")
    kw.setdefault("timestep", DT)
    return LammpsRVE(kind, tmp_path / f"cube{count}" / "rve.frame", data=tmp_path / f"cube{count}" / "rve.data",
                     interactions=LJ, **kw)


GUARD = re.compile(r"(\S+ \(.*?\)|\S+) mode omega\*dt = \S+ >= 2 \((eps_[fc]) = \S+\): the largest stable eps_[fc] "
                   r"is (\S+) for this dt, the largest stable dt (\S+) for this eps_[fc]")


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_stability_limits_are_the_numbers_the_guard_refuses_with(tmp_path, kind):
    with lj_rve(tmp_path, kind, penalty=[1e9]) as sim:
        limits = sim.stability_limits()
        assert limits and all(m.eps == 1e9 and m.timestep == DT for m in limits)
        with pytest.raises(StabilityError, match="omega dt"):
            sim.check_stability()
        with pytest.raises(SetupError) as refusal:
            sim.run(1)
        found = GUARD.findall(str(refusal.value))
        assert len(found) == len([m for m in limits if m.omega_dt >= 2])
        for m in limits:
            eps, dt = next((float(a), float(b)) for _, name, a, b in found if name == m.eps_name)
            assert m.largest_eps == pytest.approx(eps, rel=1e-7)
            assert m.largest_timestep == pytest.approx(dt, rel=1e-7)
        # at 0.9 of the largest stable time step the guard lets it run
        sim.command(f"timestep {0.9 * min(m.largest_timestep for m in limits)!r}")
        sim.check_stability()
        sim.run(1)


def test_default_penalty_is_chosen_at_the_first_run_for_omega_dt_one_half(tmp_path):
    with lj_rve(tmp_path, "D") as sim:
        before = sim.stability_limits()
        assert all(m.eps is None for m in before)
        sim.run(0)
        after = sim.stability_limits()
        stiffest = max((m for m in after if not m.rotational), key=lambda m: m.lam)
        assert stiffest.omega_dt == pytest.approx(0.5, rel=1e-12)
        assert stiffest.eps == pytest.approx(before[0].eps_default, rel=1e-12)


def test_outputs_are_named_and_computed_once_per_state(tmp_path):
    with lj_rve(tmp_path, "P", penalty=[200.0]) as sim:
        sim.minimize(ftol=1e-8)
        s0 = sim.get_property("sigma")
        sim.set_F(np.diag([0.99, 1.0, 1.0]))
        sim.minimize(ftol=1e-8)
        o = sim.outputs()
        assert sim.outputs() is o  # nothing changed: not read again
        assert sim.get_property("sigma") == pytest.approx(o.sigma[0])
        assert sim.get_property("volume") == pytest.approx(0.99 * (3 * A) ** 3, rel=1e-12)
        assert o.sigma[0, 0, 0] < s0[0, 0]  # compression
        sim.run(1)
        assert sim.outputs() is not o
        o = sim.outputs()
        sim.set_F(np.diag([0.98, 1.0, 1.0]))
        assert sim.outputs() is not o
        with pytest.raises(SetupError, match="not one of"):
            sim.get_property("pressure")


def test_a_restart_continues_the_run(tmp_path):
    """Writing a restart and continuing from it gives the unbroken trajectory."""
    common = dict(penalty=[200.0], fix_options="inertia yes")
    with lj_rve(tmp_path, "D", **common) as sim:
        sim.set_F(np.diag([1.01, 1.0, 0.99]))
        sim.command(["velocity all create 0.2 4711 mom yes rot yes", "fix I all nve"])
        sim.run(50)
        sim.write_restart(tmp_path / "mid.restart")
        sim.run(50, pre=False)
        x_unbroken, s_unbroken = sim.positions(), sim.get_property("sigma")
    with LammpsRVE("D", tmp_path / "cube1" / "rve.frame", restart=tmp_path / "mid.restart", interactions=LJ,
                   **common) as again:
        again.command("fix I all nve")
        again.run(50)
        np.testing.assert_allclose(again.positions(), x_unbroken, rtol=0, atol=1e-10)
        np.testing.assert_allclose(again.get_property("sigma"), s_unbroken, rtol=1e-8,
                                   atol=1e-10 * np.abs(s_unbroken).max())


def test_K_rves_take_their_own_F(tmp_path):
    F = np.array([np.diag([0.99, 1.0, 1.0]), np.eye(3) + 0.02 * np.eye(3)[[0]].T @ np.eye(3)[[1]]])
    with lj_rve(tmp_path, "D", count=2, penalty=[200.0]) as sim:
        assert sim.count == 2 and sim.min_det == pytest.approx(0.01)
        sim.set_F(F)
        np.testing.assert_array_equal(sim.F, F)
        sim.minimize(ftol=1e-8)
        o = sim.outputs()
        np.testing.assert_allclose(o.volume, np.linalg.det(F) * (3 * A) ** 3, rtol=1e-12)
        assert abs(o.sigma[1, 0, 1]) > 10 * abs(o.sigma[0, 0, 1])  # only the second is sheared
        assert sim.output(1).sigma == pytest.approx(o.sigma[1])
        with pytest.raises(SetupError, match="det F"):
            sim.set_F(np.diag([0.001, 1.0, 1.0]))
        np.testing.assert_array_equal(sim.F, F)  # a refused F changes nothing


def test_bad_arguments_are_named(tmp_path):
    with pytest.raises(SetupError, match="constraint must be one of D, P, S, got 'Q'"):
        LammpsRVE("Q", tmp_path / "x.frame", data=tmp_path / "x.data")
    with pytest.raises(SetupError, match="exactly one of data"):
        LammpsRVE("D", tmp_path / "x.frame")
