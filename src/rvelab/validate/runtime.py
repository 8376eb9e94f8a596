"""Error against run time: how much accuracy a given wall time buys, per constraint.

Three studies, shared by ``benchmarks/error_vs_runtime.py`` (the full sweep,
tables and plots) and ``rvelab validate --quick`` (a small part of each, table 6):

* :func:`md_windows` - MD at finite temperature: the error of the
  time-averaged stress (9.18) of an fcc Cu RVE against averaging window and
  wall time. Per constraint one LAMMPS instance: the RVE at 1 % uniaxial
  stretch, Langevin at 300 K, the dynamic stress (``inertia yes``), the
  default penalty; after equilibration a production series and a reference
  series 10 times the longest window follow each other
  (:func:`rvelab.sampling.sample_load_step`, every step sampled). The error of
  a window length is the RMS over the production's non-overlapping windows of
  the difference of their average from the reference average (largest of the
  six components), compared with the block-averaging error bar the windows
  report (:func:`rvelab.statistics.block_average`).
* :func:`relaxation_tolerances` - granular quasi-statics: the stress error
  along a load path against the relaxation tolerance ``E_kin/E_kin,max <= tol``
  of :class:`rvelab.relax.QuasiStatic` and the wall time, for the thesis's
  damping schedule (4.54) and Cundall damping; the reference of each damping
  is its own run at a very tight tolerance. Runs through the scene driver.
* :func:`penalties` - the constraint residual and the stress error against
  the penalty eps (a factor times the default, which puts the stiffest penalty
  mode at omega dt = 0.5), with the largest stable time step the fixes'
  stability guard reports for that eps, the time step used (omega dt = 0.5,
  never above the scene's) and the wall time of the load path; the
  reference is the stiffest penalty.
* :func:`exact_relaxations` - the same relaxations under ``enforce exact``
  (no penalty, so no penalty mode limits the time step), at a series of
  time steps up to where the crystal itself stops converging.

Stresses: MD in GPa, granular in LAMMPS lj units; errors are relative to the
largest stress component of the reference along the path unless stated.
"""

import tempfile
import time
import tomllib
import warnings
from pathlib import Path

import numpy as np

from rvelab.errors import ContactLossWarning

# ---------------------------------------------------------------------------- MD


def md_instance(kind, workdir, strain=0.01, temperature=300.0, seed=11, threads=1):
    """An fcc Cu RVE (3^3 cells, 172 atoms) under ``kind`` at ``temperature``, ready to sample (a LammpsRVE)."""
    from rvelab.build import fcc_cube
    from rvelab.lammps_rve import LammpsRVE
    from rvelab.sampling import initial_velocity_command, thermostat_commands
    from rvelab.validate.materials import CU_MISHIN

    work = Path(workdir)
    if not (work / "rve.data").exists():
        fcc_cube(3, CU_MISHIN.a0, mass=CU_MISHIN.mass).write(work)
    rve = LammpsRVE(kind, work / "rve.frame", data=work / "rve.data", units="metal",
                    interactions=CU_MISHIN.pair_commands().splitlines(), timestep=0.002, neighbor=1.0,
                    fix_options="inertia yes", threads=threads, where=f"MD window study, {kind}")
    rve.minimize(0.0, 1e-8, 10000, 100000)
    rve.set_F(np.diag([1 + strain, 1.0, 1.0]))
    rve.command([initial_velocity_command(2 * temperature, seed)]
                + thermostat_commands("langevin", temperature, 0.1, seed + 1))
    return rve


def md_windows(kinds=("D", "P", "S"), windows=(100, 200, 500, 1000, 2000), production=None,
               equilibration=2000, workdir=None, log=None):
    """Error of the time-averaged stress against the averaging window, per constraint.

    ``production`` (default 10 times the longest window) is cut into
    non-overlapping windows; the reference is the average over the next
    ``10 * max(windows)`` steps of the same run.

    Returns ``{kind: {...}}`` with ``windows`` (steps), ``wall`` (s per window,
    as sampled), ``rms`` (GPa, largest component of the RMS error over the
    windows), ``predicted`` (GPa, mean block-averaging error bar of a window,
    the same component), ``count`` (windows), ``reference`` (3, 3) GPa and its
    error bar ``reference_err``, ``us_per_step``.
    """
    from rvelab.statistics import block_average
    from rvelab.validate.materials import EV_A3_GPA

    windows = [int(w) for w in windows]
    longest = max(windows)
    production = int(production or 10 * longest)
    work = Path(workdir or tempfile.mkdtemp(prefix="rvelab-md-windows-"))
    iu = np.triu_indices(3)
    out = {}
    for kind in kinds:
        with md_instance(kind, work) as rve:
            rve.run(equilibration)
            t0 = time.perf_counter()
            prod = rve.sample(0, production, 1, series=True)
            t_prod = time.perf_counter() - t0
            ref = rve.sample(0, 10 * longest, 1)
        series = prod["series"]["sigma"][:, 0] * EV_A3_GPA  # (M, 3, 3)
        sigma_ref = ref["sigma"][0] * EV_A3_GPA
        rms, predicted, count = [], [], []
        for w in windows:
            m = production // w
            blocks = series[: m * w].reshape(m, w, 3, 3)
            means = blocks.mean(axis=1)
            err = np.sqrt(((means - sigma_ref) ** 2).mean(axis=0))[iu]
            bars = np.array([block_average(b)[1] for b in blocks]).mean(axis=0)[iu]
            c = int(np.argmax(err))
            rms.append(float(err[c]))
            predicted.append(float(bars[c]))
            count.append(m)
        us = t_prod / production * 1e6
        out[kind] = {"windows": windows, "wall": [w * us * 1e-6 for w in windows], "rms": rms,
                     "predicted": predicted, "count": count, "reference": sigma_ref,
                     "reference_err": ref["sigma_err"][0] * EV_A3_GPA, "reference_steps": 10 * longest,
                     "us_per_step": us, "timestep_ps": 0.002,
                     "stationary": bool(prod["stationary"][0] and ref["stationary"][0]),
                     "volume_change": float(ref["volume"][0] / prod["volume"][0] - 1.0)}
        if log:
            log(f"  MD windows {kind}: {us:.0f} us per sampled step, RMS error "
                + ", ".join(f"{w}: {e:.3f}" for w, e in zip(windows, rms)) + " GPa")
    return out


# ---------------------------------------------------------------------------- granular

GRANULAR_SCENE = """
[scene]
name = "{name}"
kind = "granular"
units = "lj"
timestep = {timestep!r}
seed = 7

[build]
data = "{rve}/rve.data"
frame = "{rve}/rve.frame"

[contact]
model = "hertz"
youngs_modulus = 1e4
poisson = 0.3
friction_angle = 25.0
normal_damping = 0.5
tangential_damping = 1.0

[constraints]
run = ["{kind}"]
{penalty}

[load]
path = "compression_shear"
compression = 0.06
compression_steps = 3
shear = 0.06
shear_steps = 3
shear_component = [1, 2]

[relax]
{relax}
"""

#: the dampings compared: the thesis's schedule with Box 9's values, the schedule as the shipped
#: scenes use it (slower growth), and Cundall's local damping
DAMPINGS = {
    "thesis Box 9": {"method": "thesis", "alpha_g0": 20.0, "n_r0": 50, "alpha_bar": 1.0},
    "thesis scenes": {"method": "thesis", "alpha_g0": 2.0, "n_r0": 100, "alpha_bar": 2000.0},
    "cundall 0.7": {"method": "cundall", "cundall": 0.7},
}


def granular_rve(workdir, n=100, seed=7):
    """The 100-sphere RVE of the granular tests (packing fraction 0.60), written once into ``workdir``."""
    from rvelab.build import granular_rve as cut
    from rvelab.build import periodic_packing

    work = Path(workdir)
    if not (work / "rve.data").exists():
        cut(periodic_packing(n, (0.8, 1.2), 0.60, dimension=3, seed=seed)).write(work)
    return work


def _toml_value(v):
    return repr(float(v)) if isinstance(v, float) else (f'"{v}"' if isinstance(v, str) else str(v))


def granular_scene(rve, kind, relax, timestep=2e-3, penalty=None, name="runtime", enforce="penalty"):
    from rvelab.scene import validate

    relax_text = "\n".join(f"{k} = {_toml_value(v)}" for k, v in relax.items())
    pen = f"penalty_{kind} = [{', '.join(repr(float(e)) for e in penalty)}]" if penalty is not None else ""
    pen += f'\nenforce = "{enforce}"\ncounted_once = "off"'
    text = GRANULAR_SCENE.format(name=name, timestep=float(timestep), rve=rve, kind=kind, penalty=pen,
                                 relax=relax_text)
    return validate(tomllib.loads(text), Path(rve) / f"{name}.toml", text)


def run_granular(scene, out):
    """Run a granular scene quietly; returns sigma (n, 3, 3), wall (s), steps, residual, converged."""
    import h5py

    from rvelab.driver import run_scene

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactLossWarning)
        run_scene(scene, out, progress=lambda line: None)
    c = scene["constraints"]["run"][0]
    with h5py.File(out) as h5:
        g = h5[c]
        return {"sigma": g["sigma"][:], "wall": float(g["wall_time"][:].sum()),
                "steps": int(g["relax_steps"][:].sum()), "residual": g["residual"][:],
                "converged": bool(np.all(g["converged"][:] == 1.0)), "volume": g["volume"][:]}


def path_error(sigma, reference, scale=None):
    """Largest component difference over the load path / largest reference component (or ``scale``).

    NaN if the scale is zero (a reference that carries no stress, e.g. a loose S frame).
    """
    scale = np.abs(reference).max() if scale is None else scale
    return float(np.abs(sigma - reference).max() / scale) if scale > 0 else float("nan")


def relaxation_tolerances(kinds=("P",), dampings=tuple(DAMPINGS), tolerances=(1e-2, 1e-3, 1e-4, 1e-5, 1e-6),
                          reference_tol=1e-10, max_steps=200000, workdir=None, log=None):
    """Stress error along the path against the relaxation tolerance, per constraint and damping.

    Returns ``{(kind, damping): {"tol": [...], "error": [...], "wall": [...], "steps": [...],
    "converged": [...], "reference": {...}}}``; the reference run's own entries
    are under ``"reference"`` (its wall time, steps, whether it converged).
    """
    work = Path(workdir or tempfile.mkdtemp(prefix="rvelab-relax-tol-"))
    rve = granular_rve(work / "rve")
    out = {}
    for kind in kinds:
        for name in dampings:
            base = {"chunk": 50, "max_steps": int(max_steps), **DAMPINGS[name]}
            tag = name.replace(" ", "-").replace(".", "")
            ref = run_granular(granular_scene(rve, kind, {**base, "tol": float(reference_tol)}),
                               work / f"{kind}-{tag}-ref.h5")
            ref["tol"] = float(reference_tol)
            row = {"tol": [], "error": [], "wall": [], "steps": [], "converged": [], "reference": ref}
            for tol in tolerances:
                r = run_granular(granular_scene(rve, kind, {**base, "tol": float(tol)}),
                                 work / f"{kind}-{tag}-{tol:g}.h5")
                row["tol"].append(float(tol))
                row["error"].append(path_error(r["sigma"], ref["sigma"]))
                row["wall"].append(r["wall"])
                row["steps"].append(r["steps"])
                row["converged"].append(r["converged"])
            out[(kind, name)] = row
            if log:
                log(f"  relaxation {kind} {name}: reference {ref['steps']} steps {ref['wall']:.1f} s; errors "
                    + ", ".join(f"{t:g}: {e:.2g}" for t, e in zip(row["tol"], row["error"])))
    return out


def largest_stable(rve, timestep=None):
    """The stability guard's limits of the translational penalty eps_f of ``rve`` (a LammpsRVE):
    (largest stable eps_f at ``timestep``, largest stable time step for the current eps_f)."""
    modes = [m for m in rve.stability_limits(timestep) if not m.rotational]
    return min(m.largest_eps for m in modes), min(m.largest_timestep for m in modes)


class PenaltyRVE:
    """fcc Cu cube (``n``^3 cells) under ``kind`` with penalty ``eps``, relaxed at 0 K by damped dynamics.

    The dynamics is ``fix rve/relax`` (the thesis's leapfrog with implicit
    mass-proportional damping, constant ``alpha`` in 1/ps), run in chunks until
    the force norm is below ``ftol``: a relaxation whose cost is set by the
    time step, which the penalty limits. ``eps=None`` leaves the fix's default.
    """

    def __init__(self, kind, workdir, n=4, eps=None, timestep=0.002, alpha=20.0, enforce="penalty"):
        from rvelab.build import fcc_cube
        from rvelab.lammps_rve import LammpsRVE
        from rvelab.validate.materials import CU_MISHIN

        work = Path(workdir) / f"cu{n}"
        if not (work / "rve.data").exists():
            fcc_cube(n, CU_MISHIN.a0, mass=CU_MISHIN.mass).write(work)
        self.kind = kind
        self.rve = LammpsRVE(kind, work / "rve.frame", data=work / "rve.data", units="metal",
                             interactions=CU_MISHIN.pair_commands().splitlines(), timestep=timestep,
                             neighbor=1.0, penalty=[] if eps is None else [eps], where=f"penalty study {kind}",
                             fix_options="enforce exact" if enforce == "exact" else "")
        self.rve.command(["thermo_style custom step pe fnorm", f"fix R all rve/relax alpha {float(alpha)!r}"])
        self.lmp = self.rve.lmp

    def relax(self, F, ftol=1e-6, chunk=100, max_steps=400000, minimize=False):
        """Set F, relax; returns (sigma (3, 3) eV/Å^3, residual, steps, seconds, converged)."""
        rve = self.rve
        rve.set_F(np.reshape(F, (3, 3)))
        t0, s0 = time.perf_counter(), rve.step
        if minimize:
            rve.command(["unfix R", "min_style cg", f"minimize 0 {ftol!r} 100000 1000000",
                         "fix R all rve/relax alpha 20.0"], where=f"penalty study {self.kind} reference")
            ok = float(self.lmp.get_thermo("fnorm")) <= ftol
        else:
            ok, steps = False, 0
            while steps < max_steps:
                rve.run(chunk)
                steps += chunk
                if float(self.lmp.get_thermo("fnorm")) <= ftol:
                    ok = True
                    break
        o = rve.output(0)
        return (o.sigma.copy(), o.residual, int(rve.step - s0), time.perf_counter() - t0, ok)

    def close(self):
        self.rve.close()
        self.lmp = None


#: the load of the penalty study: 1 % uniaxial stretch, and its stress change from F = I is compared
PENALTY_F = np.diag([1.01, 1.0, 1.0])


def _relax_pair(kind, work, n, eps, dt, ftol, timestep, enforce="penalty"):
    """Relax at F = I and at PENALTY_F with penalty eps and time step dt; returns the two results."""
    rve = PenaltyRVE(kind, work, n, eps=eps, timestep=timestep, enforce=enforce)
    try:
        rve.rve.command(f"timestep {float(dt)!r}")
        return rve.relax(np.eye(3), ftol), rve.relax(PENALTY_F, ftol)
    finally:
        rve.close()


def _cg_reference(rve):
    """The relaxations of ``rve`` (a :class:`PenaltyRVE`, closed afterwards) at F = I and PENALTY_F by CG."""
    try:
        return rve.relax(np.eye(3), ftol=1e-8, minimize=True), rve.relax(PENALTY_F, ftol=1e-8, minimize=True)
    finally:
        rve.close()


def penalties(kinds=("D", "P", "S"), factors=(1 / 16, 1 / 4, 1.0, 4.0, 16.0, 64.0, 256.0),
              reference_factor=4096.0, n=3, timestep=0.002, ftol=1e-6, edge=True, workdir=None, log=None):
    """Constraint residual and stress error against the penalty, with the guard's largest stable time step.

    Per constraint, the fcc Cu cube of ``n``^3 cells is relaxed at F = I and
    at :data:`PENALTY_F` by damped dynamics (:class:`PenaltyRVE`, to a force
    norm of ``ftol``) with the penalty ``factor`` times the default (the fix's
    choice at ``timestep``: omega dt = 0.5). The time step is
    ``min(timestep, dt_max / 4)`` (the default's margin, omega dt = 0.5), with
    dt_max the stability guard's largest stable time step for that penalty
    (from its refusal of a far too long step); with ``edge`` each penalty is
    also run at ``min(timestep, 0.9 dt_max)`` (omega dt = 1.8). The error is
    that of the stress change sigma(F) - sigma(I) against the same change
    relaxed by conjugate gradients (no time step) with ``reference_factor``
    times the default penalty.

    Returns ``{kind: {"factor", "eps", "dt_max", "dt", "residual", "error", "wall", "steps",
    "converged", "dt_edge", "wall_edge", "steps_edge", "error_edge", "change", "change_edge": lists,
    "default": eps, "reference": {...}}}`` (wall in s for both relaxations; ``change`` the stress
    change sigma(F) - sigma(I) of each run, eV/Å^3).
    """
    work = Path(workdir or tempfile.mkdtemp(prefix="rvelab-penalty-"))
    out = {}
    for kind in kinds:
        probe = PenaltyRVE(kind, work, n, eps=1e12, timestep=timestep)
        try:
            eps0 = largest_stable(probe.rve, timestep)[0] / 16.0
        finally:
            probe.close()
        s0, s1 = _cg_reference(PenaltyRVE(kind, work, n, eps=reference_factor * eps0, timestep=timestep))
        d_ref = s1[0] - s0[0]

        def error(pair):
            return float(np.abs((pair[1][0] - pair[0][0]) - d_ref).max() / np.abs(d_ref).max())

        keys = ("factor", "eps", "dt_max", "dt", "residual", "error", "wall", "steps", "converged",
                "dt_edge", "wall_edge", "steps_edge", "error_edge", "change", "change_edge")
        rows = {k: [] for k in keys}
        for f in factors:
            eps = f * eps0
            probe = PenaltyRVE(kind, work, n, eps=eps, timestep=timestep)
            try:
                dt_max = largest_stable(probe.rve)[1]
            finally:
                probe.close()
            dt = min(float(timestep), dt_max / 4.0)
            safe = _relax_pair(kind, work, n, eps, dt, ftol, timestep)
            dt_edge = min(float(timestep), 0.9 * dt_max)
            fast = _relax_pair(kind, work, n, eps, dt_edge, ftol, timestep) if edge and dt_edge > dt else safe
            values = (f, eps, dt_max, dt, safe[1][1], error(safe), safe[0][3] + safe[1][3], safe[0][2] + safe[1][2],
                      safe[0][4] and safe[1][4] and fast[0][4] and fast[1][4], dt_edge if edge else dt,
                      fast[0][3] + fast[1][3], fast[0][2] + fast[1][2], error(fast),
                      safe[1][0] - safe[0][0], fast[1][0] - fast[0][0])
            for key, v in zip(keys, values):
                rows[key].append(v)
        rows["default"] = eps0
        rows["reference"] = {"factor": reference_factor, "residual": s1[1], "wall": s0[3] + s1[3],
                             "stress_change": d_ref}
        out[kind] = rows
        if log:
            log(f"  penalty {kind}: default eps_f {eps0:.4g}; stress errors "
                + ", ".join(f"{f:g}: {e:.2g}" for f, e in zip(rows["factor"], rows["error"])))
    return out


def exact_relaxations(kinds=("D", "P", "S"), timesteps=(0.002, 0.004, 0.006, 0.008), n=3, ftol=1e-6,
                      workdir=None, log=None):
    """The penalty study's relaxations under ``enforce exact``, at each time step (ps).

    The reference is conjugate gradients under exact enforcement (no penalty
    error left). Returns ``{kind: {"dt", "error", "wall", "steps", "converged", "residual", "change":
    lists, "reference": {"change", "wall", "iterations"}}}``; a run that does not reach ``ftol``
    within the step cap (the crystal's own dynamics unstable at that dt) is kept with
    ``converged`` False.
    """
    work = Path(workdir or tempfile.mkdtemp(prefix="rvelab-exact-"))
    out = {}
    for kind in kinds:
        s0, s1 = _cg_reference(PenaltyRVE(kind, work, n, enforce="exact"))
        d_ref = s1[0] - s0[0]
        rows = {k: [] for k in ("dt", "error", "wall", "steps", "converged", "residual", "change")}
        for dt in timesteps:
            pair = _relax_pair(kind, work, n, None, dt, ftol, dt, enforce="exact")
            change = pair[1][0] - pair[0][0]
            for key, v in zip(rows, (dt, float(np.abs(change - d_ref).max() / np.abs(d_ref).max()),
                                     pair[0][3] + pair[1][3], pair[0][2] + pair[1][2], pair[0][4] and pair[1][4],
                                     pair[1][1], change)):
                rows[key].append(v)
        rows["reference"] = {"change": d_ref, "wall": s0[3] + s1[3], "iterations": s0[2] + s1[2]}
        out[kind] = rows
        if log:
            log(f"  exact {kind}: stress errors " + ", ".join(
                f"dt {d * 1000:g} fs: {e:.2g}{'' if c else ' (not converged)'}"
                for d, e, c in zip(rows["dt"], rows["error"], rows["converged"])))
    return out


def granular_enforcement(kinds=("D", "P"), factors=(1 / 4, 1.0, 4.0, 16.0, 64.0), timesteps=(2e-3, 3e-3, 4e-3),
                         tol=1e-6, reference_tol=1e-10, damping="cundall 0.7", workdir=None, log=None):
    """The granular RVE's path (100 spheres, compression 6 % then shear 6 %) with the penalty against exact.

    Per constraint: the reference is exact enforcement at ``reference_tol``; the penalty runs use
    ``factor`` times the default (omega dt = 0.5 at the scene's 2e-3), at the time step that keeps
    omega dt = 0.5 (2e-3 / sqrt(factor) above factor 1); the exact runs use each of ``timesteps``
    (only the contacts limit it). All relax to ``tol``. Returns ``{kind: {"penalty": {...},
    "exact": {...}, "reference": {...}}}`` with error along the path, wall, steps, converged.
    """
    work = Path(workdir or tempfile.mkdtemp(prefix="rvelab-granular-exact-"))
    rve = granular_rve(work / "rve")
    base = {"chunk": 50, "max_steps": 400000, **DAMPINGS[damping]}
    out = {}
    for kind in kinds:
        ref = run_granular(granular_scene(rve, kind, {**base, "tol": float(reference_tol)}, enforce="exact"),
                           work / f"{kind}-exact-ref.h5")
        eps0 = _granular_default_penalty(rve, kind, base, work)
        pen = {k: [] for k in ("factor", "eps", "dt", "error", "wall", "steps", "converged")}
        for f in factors:
            dt = 2e-3 / max(1.0, np.sqrt(f))
            scene = granular_scene(rve, kind, {**base, "tol": float(tol)}, timestep=dt, penalty=[f * eps0])
            r = run_granular(scene, work / f"{kind}-pen-{f:g}.h5")
            for key, v in zip(pen, (f, f * eps0, dt, path_error(r["sigma"], ref["sigma"]), r["wall"], r["steps"],
                                    r["converged"])):
                pen[key].append(v)
        ex = {k: [] for k in ("dt", "error", "wall", "steps", "converged")}
        for dt in timesteps:
            r = run_granular(granular_scene(rve, kind, {**base, "tol": float(tol)}, timestep=dt, enforce="exact"),
                             work / f"{kind}-exact-{dt:g}.h5")
            for key, v in zip(ex, (dt, path_error(r["sigma"], ref["sigma"]), r["wall"], r["steps"], r["converged"])):
                ex[key].append(v)
        out[kind] = {"penalty": pen, "exact": ex, "reference": {"wall": ref["wall"], "steps": ref["steps"],
                                                                  "converged": ref["converged"]}}
        if log:
            log(f"  granular {kind}: penalty errors " + ", ".join(f"{f:g}: {e:.2g}" for f, e in
                                                                 zip(pen["factor"], pen["error"]))
                + "; exact " + ", ".join(f"dt {d:g}: {e:.2g}" for d, e in zip(ex["dt"], ex["error"])))
    return out


def _granular_default_penalty(rve, kind, relax, work):
    """The penalty the fix chooses for the granular RVE at the scene's time step (omega dt = 0.5)."""
    from rvelab.scene_rve import prepare_rve, scene_rve

    scene = granular_scene(rve, kind, {**relax, "tol": 1e-4})
    data, frame, _ = prepare_rve(scene, work, resume=False)
    sim = scene_rve(scene, kind, data, frame, work)
    try:
        return largest_stable(sim, scene["scene"]["timestep"])[0] / 16.0
    finally:
        sim.close()


# ---------------------------------------------------------------------------- the quick table

#: the quick (CI) part of each study
QUICK = {
    "md": {"windows": (100, 400), "production": 1600, "equilibration": 1000},
    "relax": {"kinds": ("P",), "dampings": ("thesis scenes", "cundall 0.7"), "tolerances": (1e-2, 1e-4),
              "reference_tol": 1e-8, "max_steps": 20000},
    "penalty": {"kinds": ("D", "P", "S"), "factors": (0.25, 1.0, 4.0), "reference_factor": 1024.0, "edge": False},
}

#: pass criteria of the quick table: error bars within a factor 2 of the measured RMS error; the
#: granular stress at tol 1e-4 within 2 % of its tight-tolerance reference; orders in 1/eps within 0.3 of 1
ERRBAR_FACTOR = 2.0
RELAX_TOL_ERROR = 0.02
ORDER_TOL = 0.3


def _order(x, y):
    """Slope of log y against log x (least squares)."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def run(quick=True, log=None, workdir=None):
    """Table 6 of ``rvelab validate``: a small part of each error-against-run-time study.

    The same in the quick and the full run (``quick`` is accepted for symmetry):
    the full sweeps are ``benchmarks/error_vs_runtime.py``.
    """
    from rvelab.validate.report import Row, Table

    if workdir is None:
        with tempfile.TemporaryDirectory(prefix="rvelab-runtime-") as tmp:
            return run(quick, log, tmp)
    t0 = time.perf_counter()
    work = Path(workdir)
    table = Table("runtime", "6. Error against run time (small versions of benchmarks/error_vs_runtime.py)")
    q = QUICK

    md = md_windows(workdir=work / "md", log=log, **q["md"])
    w0, w1 = q["md"]["windows"]
    for kind, r in md.items():
        note = "" if r["stationary"] else (f"not stationary: the frame volume changes by "
                                           f"{100 * r['volume_change']:+.2f} % from the windows to the reference")
        for i, w in enumerate(r["windows"]):
            table.add(Row.info(f"MD {kind}: RMS error of the {w}-step average ({r['count'][i]} windows, "
                               f"{r['wall'][i]:.2f} s each) vs a {r['reference_steps']}-step reference",
                               r["rms"][i], unit="GPa", note=note))
        ratio = r["predicted"][0] / r["rms"][0]
        label = f"MD {kind}: block-averaging error bar / RMS error, {w0}-step windows"
        if kind == "S":
            table.add(Row.info(label, ratio, 1.0, note=note or "S: stationarity not required"))
        else:
            err = abs(np.log2(ratio))
            table.add(Row(label, ratio, 1.0, err, np.log2(ERRBAR_FACTOR), bool(err <= np.log2(ERRBAR_FACTOR)), "",
                          f"pass: within a factor {ERRBAR_FACTOR:g}; error = |log2 ratio|"))

    relax = relaxation_tolerances(workdir=work / "relax", log=log, **q["relax"])
    refs = {}
    for (kind, name), r in relax.items():
        refs[name] = r["reference"]["sigma"]
        for tol, e, wall, steps in zip(r["tol"], r["error"], r["wall"], r["steps"]):
            label = f"granular {kind}, {name}: stress at tol {tol:g} ({steps} steps, {wall:.2f} s) vs tol " \
                    f"{q['relax']['reference_tol']:g}"
            if tol == min(r["tol"]):
                table.add(Row(label, e, 0.0, e, RELAX_TOL_ERROR, bool(e <= RELAX_TOL_ERROR), "",
                              "largest component difference over the path / path scale"))
            else:
                table.add(Row.info(label, e))
        table.add(Row.info(f"granular {kind}, {name}: reference run ({r['reference']['steps']} steps, "
                           f"{r['reference']['wall']:.1f} s, converged {r['reference']['converged']})",
                           r["reference"]["wall"], unit="s"))
    names = list(refs)
    if len(names) > 1:
        a, b = refs[names[0]], refs[names[1]]
        table.add(Row.info(f"granular: reference of '{names[0]}' vs reference of '{names[1]}'",
                           path_error(a, b, max(np.abs(a).max(), np.abs(b).max())),
                           note="the relaxed state depends on the damping (frictional history)"))

    pen = penalties(workdir=work / "penalty", log=log, **q["penalty"])
    for kind, r in pen.items():
        eps, err, res = np.array(r["eps"]), np.array(r["error"]), np.array(r["residual"])
        p_err, p_res = -_order(eps, err), -_order(eps, res)
        table.add(Row.compare(f"penalty {kind}: order of the stress error in 1/eps (factors "
                              f"{', '.join(f'{f:g}' for f in r['factor'])} of the default)", p_err, 1.0, ORDER_TOL,
                              scale=1.0))
        table.add(Row.compare(f"penalty {kind}: order of the constraint residual in 1/eps", p_res, 1.0, ORDER_TOL,
                              scale=1.0))
        c = np.array(r["dt_max"]) * np.sqrt(eps)
        spread = float(np.ptp(c) / c.mean())
        table.add(Row(f"penalty {kind}: guard's largest stable dt x sqrt(eps) is constant", float(c.mean()),
                      float(c.mean()), spread, 1e-6, bool(spread <= 1e-6), "", "omega^2 = eps lambda"))
        i = list(r["factor"]).index(1.0)
        table.add(Row.info(f"penalty {kind}: stress error at the default penalty (eps_f {r['eps'][i]:.4g}, "
                           f"dt {1000 * r['dt'][i]:g} fs, {r['wall'][i]:.2f} s)", r["error"][i]))
    table.notes += [
        "MD: fcc Cu 3^3 cells (172 atoms), F11 = 1.01, Langevin 300 K, dynamic stress, default penalty; windows "
        "and reference from one run, every step sampled.",
        "granular: 100 spheres, compression 6 % then shear F12 = 0.06 in 6 load steps under P, through the driver.",
        "penalty: fcc Cu 3^3 cells relaxed at 0 K by fix rve/relax (alpha 20/ps) to a force norm of 1e-6 eV/Å at "
        "dt = min(2 fs, dt_max / 4); error of sigma(1.01) - sigma(I) against conjugate gradients at "
        f"{q['penalty']['reference_factor']:g} x the default penalty.",
    ]
    table.wall = time.perf_counter() - t0
    return table, {"md": md, "relax": relax, "penalty": pen}
