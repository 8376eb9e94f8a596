"""Total-energy drift in NVE under exact D, P and S, against the unconstrained crystal.

An LJ fcc cube (lj/smooth/linear, r_c = 2.5, reduced density 0.9, 3 cells with
its far faces: 172 atoms), relaxed at 0 K, then held by an exact frame
constraint at F = (0.98, 0.01, 0; 0, 1, 0; 0, 0, 1.01) or left free (the
unconstrained cluster at F = 1), beside LAMMPS's own periodic box of the same
crystal, unstrained and strained by the same F (change_box). Velocities at
T = 0.2, velocity Verlet (fix nve), the total energy every 10 steps over
``--steps`` steps at Δt = 0.002 and at Δt = 0.001 (twice the steps: the same
time).

Printed per case and seed: the trend of the relative total energy per unit
time (a least-squares line over all but the first 1 %), the same as a change
per 10^4 steps of Δt = 0.002, that trend over the second half only ("late"),
the standard deviation about the mean (the bounded fluctuation of a
symplectic integrator) and the largest shift of the mean of a tenth of the
run from the first tenth's, in standard deviations ("moved": a drift grows
it with the run, a bounded error does not). A constraint force that did
work would give a trend per unit time that does not shrink with Δt or with
the length of the run; the integrator's own error shrinks with a power of
Δt, and a slow relaxation of the state (S under load) shows as a trend over
short runs that a long one averages out.

With ``--shadow-every N`` it also prints the drift of velocity Verlet's shadow
energy H̃ (rvelab.shadow_energy: E without its bounded O(Δt²) error, whose mean
moves with the state) across the run, per 10^4 steps, with its error bar
(rvelab.statistics.drift), and H̃'s standard deviation.

    .venv/bin/python benchmarks/nve_drift.py [--steps 100000] [--seeds 11 12] [--dts 0.002 0.001]
        [--cases "free cluster" "exact S"] [--pair "lj/gromacs 2.0 2.5"] [--temperature 0.2] [--equilibrate 0]
        [--shadow-every 200]
"""

import argparse
import tempfile
from pathlib import Path

import numpy as np

import rvelab
from rvelab.build import fcc_cube
from rvelab.builders.surface import rereferenced
from rvelab.frame import Frame
from rvelab.shadow_energy import verlet_shadow_energy
from rvelab.statistics import drift

A_LJ = (4 / 0.9) ** (1 / 3)  # fcc lattice constant at reduced density 0.9
F = (0.98, 0.01, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.01)
STYLES = {"D": "rve/linear", "P": "rve/periodic", "S": "rve/traction"}
PAIR = ["pair_style lj/smooth/linear 2.5", "pair_coeff * * 1.0 1.0"]
CASES = ["free cluster", "exact D", "exact P", "exact S", "box, unstrained", "box, strained"]


def cluster(lmp, work, kind):
    """The relaxed cube under an exact frame constraint (kind D, P, S) or free (None)."""
    fcc_cube(3, A_LJ).write(work)
    lmp.commands_string(f"""
        units lj
        atom_style atomic
        atom_modify map array
        boundary s s s
        read_data {work / 'rve.data'}
        {PAIR[0]}
        {PAIR[1]}
        neighbor 0.3 bin
        minimize 0 1e-12 10000 100000
    """)
    if kind is not None:
        # the frame's area vectors and |V| of the relaxed cluster (the fix's reference positions)
        n = lmp.get_natoms()
        x = np.zeros((n, 3))
        x[np.asarray(lmp.numpy.extract_atom("id"))[:n] - 1] = lmp.numpy.extract_atom("x")[:n]
        rereferenced(Frame.read(work / "rve.frame"), x).write(work / "relaxed.frame")
        lmp.command(f"fix C all {STYLES[kind]} frame {work / 'relaxed.frame'} F {' '.join(map(str, F))} "
                    f"enforce exact")


def periodic_box(lmp, strained):
    """The same crystal in LAMMPS's periodic box (3^3 cells, 108 atoms), strained by F or not."""
    lmp.commands_string(f"""
        units lj
        atom_style atomic
        atom_modify map array
        lattice fcc 0.9
        region b prism 0 3 0 3 0 3 0 0 0
        create_box 1 b
        create_atoms 1 box
        mass 1 1.0
        {PAIR[0]}
        {PAIR[1]}
        minimize 0 1e-12 10000 100000
    """)
    if strained:
        lo, hi = lmp.extract_box()[:2]
        ly = hi[1] - lo[1]
        lmp.command(f"change_box all x scale {F[0]} z scale {F[8]} xy final {F[1] * ly!r} remap")


def energy_series(case, seed, steps, dt, temperature=0.2, equilibrate=0, shadow_every=0):
    """Relative total energy every 10 steps of an NVE run (after ``equilibrate`` NVE steps);
    with ``shadow_every`` > 0, the total and the shadow energy every that many steps."""
    lmp = rvelab.lammps_instance()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            if case.startswith("box"):
                periodic_box(lmp, case == "box, strained")
            else:
                cluster(lmp, Path(tmp), None if case == "free cluster" else case[-1])
            lmp.commands_string(f"""
                timestep {dt}
                velocity all create {temperature} {seed} mom yes rot yes
                fix I all nve
                variable E equal pe+ke
                thermo_modify norm no
                run {equilibrate} post no
            """)
            e, h = [], []
            every = shadow_every or 10
            for _ in range(steps // every):
                # the shadow energy moves the atoms (run 0), so the next run needs its setup
                lmp.command(f"run {every} {'post no' if shadow_every else 'pre no post no'}")
                e.append(lmp.extract_variable("E"))
                if shadow_every:
                    h.append(verlet_shadow_energy(lmp, e[-1], dt))
    finally:
        lmp.close()
    e, h = np.array(e), np.array(h)
    return e / abs(e[0]), h / abs(e[0])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=100000, help="steps at dt = 0.002 (twice as many at 0.001)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[11, 12])
    ap.add_argument("--pair", default=PAIR[0].split(None, 1)[1],
                    help="the pair style and its arguments (coefficients 1 1), e.g. 'lj/gromacs 2.0 2.5', "
                         "smooth to the second derivative at its cutoff where lj/smooth/linear is to the first")
    ap.add_argument("--cases", nargs="+", default=CASES, choices=CASES, metavar="CASE")
    ap.add_argument("--dts", type=float, nargs="+", default=[0.002, 0.001],
                    help="time steps; each runs the time of --steps steps at 0.002")
    ap.add_argument("--temperature", type=float, default=0.2)
    ap.add_argument("--equilibrate", type=int, default=0, help="NVE steps run before the energy is sampled")
    ap.add_argument("--shadow-every", type=int, default=0,
                    help="also the drift of velocity Verlet's shadow energy (rvelab.shadow_energy), sampled "
                         "with E every this many steps (three force calls each); 0: off")
    args = ap.parse_args()
    PAIR[0] = f"pair_style {args.pair}"
    print(f"pair_style {args.pair}, T = {args.temperature}, sampled after {args.equilibrate} steps; "
          f"trends per 10^4 steps of 0.002; 'late': over the second half; 'moved': the largest shift "
          f"of a tenth's mean from the first tenth's, in std")
    shadow = args.shadow_every > 0
    print(f"{'case':16s} {'dt':>6s} {'seed':>4s} {'trend/time':>11s} {'per 1e4 x 0.002':>15s} {'late':>9s} "
          f"{'std':>9s} {'moved':>6s}" + (f" {'shadow drift':>12s} {'+-':>8s} {'shadow std':>10s}" if shadow else ""))
    for dt in args.dts:
        steps = int(round(args.steps * 0.002 / dt))
        for case in args.cases:
            for seed in args.seeds:
                e, h = energy_series(case, seed, steps, dt, args.temperature, args.equilibrate, args.shadow_every)
                t = np.arange(len(e)) * (args.shadow_every or 10) * dt
                skip, half = len(e) // 100, len(e) // 2
                trend = np.polyfit(t[skip:], e[skip:], 1)[0]
                late = np.polyfit(t[half:], e[half:], 1)[0]
                std = e[skip:].std()
                tenths = np.array_split(e[skip:], 10)
                moved = max(abs(p.mean() - tenths[0].mean()) for p in tenths) / std
                row = (f"{case:16s} {dt:6.3f} {seed:4d} {trend:11.2e} {trend * 1e4 * 0.002:15.2e} "
                       f"{late * 1e4 * 0.002:9.2e} {std:9.2e} {moved:6.2f}")
                if shadow:
                    # the drift across the run, per 10^4 steps of 0.002 (the same time at any dt)
                    d, err, _ = drift(h)
                    per = 1e4 * 0.002 / (steps * dt)
                    row += f" {d * per:12.2e} {err * per:8.1e} {h.std():10.2e}"
                print(row, flush=True)


if __name__ == "__main__":
    main()
