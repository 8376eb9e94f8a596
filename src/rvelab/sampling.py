"""Dynamic sampling of rve fixes: thermostats and the time-averaged stress of a load step.

At finite temperature the homogenized Cauchy stress is the time average (9.18)
of the instantaneous stress (9.17), which the rve fixes output with
``inertia yes``, over a window in which the RVE is dynamically stationary
(9.19). Per load step the thesis relaxes 1000 steps at frozen F and averages
over the last 500 (10.1.1); :func:`sample_load_step` does that for all K RVEs
of one fix and adds the statistical error of each average (block averaging,
:mod:`rvelab.statistics`) and a stationarity flag.

* :func:`thermostat_commands` — LAMMPS commands of an NVT (Nosé–Hoover,
  Langevin, csvr) or NVE integrator, :func:`thermostat_fix_ids` their IDs;
* :func:`initial_velocity_command` — the ``velocity`` command that starts it;
* :func:`sample_load_step` — relax, then sample, and return the averages;
* :func:`block_average`, :func:`stationary` (re-exported from
  :mod:`rvelab.statistics`).

See ``doc/sampling.md``.
"""

import math
import re

import numpy as np

from rvelab.errors import SetupError
from rvelab.outputs import NOUT, OPK1, OSIGMA, OVOL
from rvelab.statistics import (
    DRIFT_MIN_BLOCKS,
    block_average,
    correlation_time,
    drift,
    drift_statistic,
    stationary,
)

__all__ = [
    "THERMOSTATS",
    "LOAD_STEP_THRESHOLD",
    "thermostat_commands",
    "thermostat_fix_ids",
    "initial_velocity_command",
    "sample_load_step",
    "block_average",
    "stationary",
    "drift",
    "drift_statistic",
    "correlation_time",
]

#: thermostat kinds and what they run
THERMOSTATS = {
    "nose-hoover": "fix nvt (Nosé–Hoover chain, NVT)",
    "langevin": "fix langevin + fix nve (NVT)",
    "csvr": "fix temp/csvr + fix nve (NVT, Bussi-Donadio-Parrinello velocity rescaling)",
    "none": "fix nve only (NVE)",
}

#: threshold (error bars of the drift) of the per-RVE stationarity flag of a load step: it combines
#: 7 tests (6 stress components and the kinetic energy), so it is above the 3 of a single series
LOAD_STEP_THRESHOLD = 4.0

_ID = re.compile(r"^[A-Za-z0-9_]+$")
_MAX_SEED = 900_000_000  # LAMMPS's random number generators take 0 < seed <= 9e8


def _name(value, what, where):
    if not isinstance(value, str) or not _ID.match(value):
        raise SetupError(f"{where}: {what} must be a LAMMPS ID (letters, digits, underscores), got {value!r}")
    return value


def _positive(value, what, where, units, allow_zero=False):
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = math.nan
    ok = math.isfinite(v) and (v >= 0 if allow_zero else v > 0)
    if isinstance(value, bool) or not ok:
        bound = ">= 0" if allow_zero else "> 0"
        raise SetupError(f"{where}: {what} must be a finite number {bound} ({units}), got {value!r}")
    return v


def _seed(value, where):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 0 < value <= _MAX_SEED:
        raise SetupError(f"{where}: seed must be an integer from 1 to {_MAX_SEED}, got {value!r}")
    return int(value)


def thermostat_commands(kind, temperature, damp, seed, group="all", fix_id="thermo"):
    """LAMMPS commands that integrate ``group`` at ``temperature`` with thermostat ``kind``.

    Parameters
    ----------
    kind : {"nose-hoover", "langevin", "csvr", "none"}
        ``"nose-hoover"``: ``fix {fix_id}_nvt group nvt temp T T damp`` (a
        Nosé–Hoover chain acting on the velocities; deterministic).
        ``"langevin"``: ``fix {fix_id}_langevin group langevin T T damp seed``
        plus ``fix {fix_id}_nve group nve`` (friction -m v/damp and random
        forces on every atom). ``"csvr"``: ``fix {fix_id}_csvr group temp/csvr
        T T damp seed`` plus ``fix {fix_id}_nve group nve`` (stochastic
        velocity rescaling, Bussi et al. 2007). ``"none"``: ``fix {fix_id}_nve
        group nve`` (NVE; ``temperature`` and ``damp`` are checked but not used).
    temperature : float
        Target temperature (temperature units), > 0.
    damp : float
        Relaxation time of the thermostat (time units, e.g. ps for
        ``units metal``), > 0; about 50-100 time steps.
    seed : int or None
        Seed of the random forces (langevin) or rescaling (csvr), 1 .. 9e8;
        None is allowed for "nose-hoover" and "none". Independent runs need
        different seeds here *and* in :func:`initial_velocity_command`.
    group : str
        Group of the integrated atoms.
    fix_id : str
        Prefix of the fix IDs (:func:`thermostat_fix_ids`). The thermostat
        fixes get a suffix because ``fix nvt`` and ``fix temp/csvr`` create a
        compute ``{their ID}_temp``, and ``thermo_temp`` is LAMMPS's own.

    Returns
    -------
    list of str
        Commands, in order; no ``velocity`` command (see :func:`initial_velocity_command`).

    Raises
    ------
    SetupError
        Unknown ``kind``, non-positive or non-finite ``temperature`` or ``damp``,
        a bad ``seed`` or ID; the message names the value and what is allowed.

    Notes
    -----
    The dynamic stress of the rve fixes (``inertia yes``, thesis 9.17) takes
    m a from the total force on each atom, so the Langevin friction and random
    forces enter the instantaneous stress: its time average is unbiased, but
    its fluctuation is white noise of large amplitude (for the 3^3-cell Cu cube
    at 300 K and damp = 50 steps about 35 times that under Nosé–Hoover), which
    only more samples reduce (sample every step). Nosé–Hoover and csvr act on
    velocities and leave the stress clean, but they thermostat only the total
    kinetic energy: a small, nearly harmonic crystal keeps the memory of its
    initial velocities for longer than a load step, and the block-averaging error
    bar then misses it (``doc/sampling.md``). Langevin gives honest error bars.
    """
    where = "thermostat"
    if kind not in THERMOSTATS:
        allowed = ", ".join(f"'{k}' ({v})" for k, v in THERMOSTATS.items())
        raise SetupError(f"{where}: unknown kind {kind!r}; allowed: {allowed}")
    where = f"thermostat '{kind}'"
    ids = thermostat_fix_ids(kind, fix_id)
    group = _name(group, "group", where)
    t = _positive(temperature, "temperature", where, "temperature units; 0 K static runs use no thermostat")
    d = _positive(damp, "damp", where, "time units")
    stochastic = kind in ("langevin", "csvr")
    s = _seed(seed, where) if stochastic or seed is not None else None
    if kind == "nose-hoover":
        return [f"fix {ids[0]} {group} nvt temp {t!r} {t!r} {d!r}"]
    if kind == "langevin":
        return [f"fix {ids[0]} {group} langevin {t!r} {t!r} {d!r} {s}", f"fix {ids[1]} {group} nve"]
    if kind == "csvr":
        return [f"fix {ids[0]} {group} temp/csvr {t!r} {t!r} {d!r} {s}", f"fix {ids[1]} {group} nve"]
    return [f"fix {ids[0]} {group} nve"]


def thermostat_fix_ids(kind, fix_id="thermo"):
    """IDs of the fixes :func:`thermostat_commands` defines, in its order (to ``unfix`` them).

    "nose-hoover": ``{fix_id}_nvt``; "langevin": ``{fix_id}_langevin``,
    ``{fix_id}_nve``; "csvr": ``{fix_id}_csvr``, ``{fix_id}_nve``; "none":
    ``{fix_id}_nve``.
    """
    if kind not in THERMOSTATS:
        allowed = ", ".join(f"'{k}'" for k in THERMOSTATS)
        raise SetupError(f"thermostat: unknown kind {kind!r}; allowed: {allowed}")
    fix_id = _name(fix_id, "fix_id", f"thermostat '{kind}'")
    return {"nose-hoover": [f"{fix_id}_nvt"], "langevin": [f"{fix_id}_langevin", f"{fix_id}_nve"],
            "csvr": [f"{fix_id}_csvr", f"{fix_id}_nve"], "none": [f"{fix_id}_nve"]}[kind]


#: thermostats with a random stream: :func:`load_step_seed` restarts it every load step
RESEEDED = ("langevin", "csvr")


def load_step_seed(seed, k):
    """The seed of a stochastic thermostat in load step ``k`` of a run with seed ``seed`` (1 .. 9e8).

    LAMMPS writes no random-number state to a restart file, so a thermostat
    created anew after ``read_restart`` would start its stream from the
    scene's seed again. A scene run restarts the stream in every load step
    from (seed, k), in the uninterrupted run and in a resumed one alike, so a
    resume continues with the same random forces.
    """
    import hashlib

    s = _seed(seed, "load_step_seed")
    h = hashlib.sha256(f"rvelab load step {s} {int(k)}".encode()).digest()
    return 1 + int.from_bytes(h[:8], "big") % _MAX_SEED


def initial_velocity_command(temperature, seed, group="all"):
    """``velocity`` command drawing Gaussian velocities at ``temperature``.

    Zero total linear and angular momentum (``mom yes rot yes``); ``loop
    geom`` makes the velocities depend on the atoms' positions and the seed
    only, not on the number of MPI ranks. In a crystal about half the kinetic
    energy flows into the potential energy at first; the thermostat brings it
    back within a few ``damp`` (or start at twice the temperature).
    """
    where = "initial velocities"
    t = _positive(temperature, "temperature", where, "temperature units", allow_zero=True)
    s = _seed(seed, where)
    group = _name(group, "group", where)
    return f"velocity {group} create {t!r} {s} dist gaussian mom yes rot yes loop geom"


def _count(value, what, minimum):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise SetupError(f"sample_load_step: {what} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _run(lmp, steps, pre, fix_id):
    try:
        lmp.command(f"run {steps} pre {'yes' if pre else 'no'} post no")
    except Exception as exc:  # the lammps module raises plain Exception
        raise SetupError(f"sample_load_step(fix {fix_id}): LAMMPS run of {steps} steps failed: {exc}") from exc


def _energies(lmp, norm):
    """Total kinetic and potential energy of the instance, after a run.

    ``ke`` is LAMMPS's thermo keyword (sum of m v^2 / 2 of the thermo
    temperature's group), undone from ``thermo_modify norm``; ``pe`` is the
    always-present compute ``thermo_pe`` (total, whatever the thermo style),
    tallied on the last step of every run because thermo output happens there.
    """
    from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR

    scale = lmp.get_natoms() if norm else 1.0
    return lmp.get_thermo("ke") * scale, lmp.extract_compute("thermo_pe", LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR)


def sample_load_step(lmp, fix_id, n_relax, n_avg, every=10, *, threshold=LOAD_STEP_THRESHOLD,
                     n_blocks=None, series=False):
    """Relax ``n_relax`` steps, then time-average the outputs of all RVEs of ``fix_id`` over ``n_avg``.

    The instance must be ready to run: the rve fix (``inertia yes`` for the
    dynamic stress 9.17), an integrator/thermostat and the current F. Nothing
    is added to it: the steps are run as ``run n_relax`` followed by
    ``run every pre no`` chunks, and after each chunk one sample of every RVE's
    outputs (``rvelab.library.output_array``) and of the energies is taken, so
    the window holds ``n_avg // every`` samples at steps ``n_relax + every``,
    ... , ``n_relax + n_avg``. The first run has ``pre yes``, so an F set
    before the call is applied (and remapped) at its start.

    Parameters
    ----------
    lmp : lammps.lammps
    fix_id : str
        ID of an rve fix (``rve/linear``, ``rve/periodic``, ``rve/traction``).
    n_relax : int
        Steps at frozen F before the averaging window (>= 0). The thesis runs
        1000 steps per load step and averages over the last 500: n_relax = n_avg = 500.
    n_avg : int
        Steps of the averaging window, a multiple of ``every`` (thesis 500).
    every : int
        Sampling interval in steps.
    threshold : float
        Stationarity threshold, in error bars of the drift (:func:`stationary`);
        default 4 because each RVE's flag combines 7 tests.
    n_blocks : int, optional
        Fixed number of blocks for the error bars; default automatic per component.
    series : bool
        Also return the sampled series (key ``"series"``).

    Returns
    -------
    dict
        ``sigma`` (K, 3, 3) time-averaged Cauchy stress (9.18), force/area units;
        ``sigma_err`` (K, 3, 3) its standard error by block averaging;
        ``P``, ``P_err`` (K, 3, 3) the same for the first Piola–Kirchhoff stress;
        ``volume`` (K,) time-averaged current volume;
        ``kinetic_energy``, ``potential_energy`` (float) time averages of the
        *totals* of the whole instance (all atoms, energy units; LAMMPS's thermo
        ``ke`` and ``pe`` multiplied by the atom count if ``thermo_modify norm``
        is on; the potential energy includes the penalty energy of fixes with
        ``fix_modify energy yes``), with ``kinetic_energy_err``, ``potential_energy_err``;
        ``stationary`` (K,) bool: no component of the symmetric part of RVE k's
        stress and not the kinetic energy (9.19) drifts by ``threshold`` or more
        error bars of the drift; ``stationary_kinetic`` (bool) the kinetic
        energy alone; ``drift_z`` (K, 3, 3) the stress drift in its error bars;
        ``kinetic_drift_z`` (float); ``correlation_time`` (K, 3, 3) of sigma, in
        steps; ``n_blocks`` (K, 3, 3) blocks of the sigma error bars;
        ``samples`` (int) samples in the window; ``every``, ``steps``
        (``n_relax + n_avg``); with ``series=True`` also ``series``: a dict of
        ``step`` (M,), ``sigma`` (M, K, 3, 3), ``volume`` (M, K),
        ``kinetic_energy`` and ``potential_energy`` (M,).

    Raises
    ------
    SetupError
        Bad counts, ``n_avg`` not a multiple of ``every``, fewer than 8 samples,
        a fix that is not an rve fix, or a failed LAMMPS run.
    """
    from rvelab.library import output_array, rve_count

    fix_id = _name(fix_id, "fix_id", "sample_load_step")
    n_relax = _count(n_relax, "n_relax", 0)
    every = _count(every, "every", 1)
    n_avg = _count(n_avg, "n_avg", every)
    if n_avg % every:
        raise SetupError(f"sample_load_step: n_avg ({n_avg}) must be a multiple of every ({every})")
    m = n_avg // every
    if m < DRIFT_MIN_BLOCKS:
        raise SetupError(
            f"sample_load_step: {m} samples (n_avg {n_avg} / every {every}) are too few for an error bar "
            f"and the stationarity check; need >= {DRIFT_MIN_BLOCKS}"
        )
    if not threshold > 0:
        raise SetupError(f"sample_load_step: threshold must be > 0 (error bars of the drift), got {threshold}")
    # fails early, with the fix named, if fix_id is not an rve fix (outputs exist only after a run)
    rve_count(lmp, fix_id)

    step0 = lmp.extract_global("ntimestep")
    first = True
    if n_relax:
        _run(lmp, n_relax, True, fix_id)
        first = False
    rows, ke, pe, steps = [], np.empty(m), np.empty(m), np.empty(m, dtype=np.int64)
    for i in range(m):
        _run(lmp, every, first, fix_id)
        first = False
        if i == 0:  # set at the start of a run (thermo init), so read after one
            norm = lmp.extract_setting("thermo_norm") == 1
        rows.append(output_array(lmp, fix_id))
        ke[i], pe[i] = _energies(lmp, norm)
        steps[i] = lmp.extract_global("ntimestep")
    out = np.stack(rows)  # (M, K, NOUT)
    assert out.shape[2] == NOUT
    sig = out[:, :, OSIGMA : OSIGMA + 9].reshape(m, -1, 3, 3)
    pk1 = out[:, :, OPK1 : OPK1 + 9].reshape(m, -1, 3, 3)
    vol = out[:, :, OVOL]

    sigma, sigma_err, nb = block_average(sig, n_blocks)
    p, p_err, _ = block_average(pk1, n_blocks)
    ke_mean, ke_err, _ = block_average(ke, n_blocks)
    pe_mean, pe_err, _ = block_average(pe, n_blocks)
    sym = 0.5 * (sig + np.swapaxes(sig, -1, -2))
    z = np.asarray(drift_statistic(sym))
    iu = np.triu_indices(3)
    stress_ok = np.all(np.abs(z[:, iu[0], iu[1]]) < threshold, axis=1)
    z_ke = float(drift_statistic(ke))
    ke_ok = bool(abs(z_ke) < threshold)
    result = {
        "sigma": sigma,
        "sigma_err": sigma_err,
        "P": p,
        "P_err": p_err,
        "volume": vol.mean(axis=0),
        "kinetic_energy": float(ke_mean),
        "kinetic_energy_err": float(ke_err),
        "potential_energy": float(pe_mean),
        "potential_energy_err": float(pe_err),
        "stationary": stress_ok & ke_ok,
        "stationary_kinetic": ke_ok,
        "drift_z": z,
        "kinetic_drift_z": z_ke,
        "correlation_time": np.asarray(correlation_time(sig, n_blocks)) * every,
        "n_blocks": nb,
        "samples": m,
        "every": every,
        "steps": int(steps[-1] - step0),
    }
    if series:
        result["series"] = {"step": steps, "sigma": sig, "volume": vol, "kinetic_energy": ke,
                            "potential_energy": pe}
    return result
