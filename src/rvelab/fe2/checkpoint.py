"""The checkpoints of an FE² run, in the result file's group ``/checkpoint``.

* After every load step: the macro state (displacements, velocities, damping,
  step, the modulus estimate), the last F and P, the instance sizes and the
  restart file of every LAMMPS instance. ``--resume`` continues with the next
  load step.
* Inside a load step (``/checkpoint/in_step``): written when the run is
  stopped by a signal, at the next macro iteration, and every
  ``[output] checkpoint_iterations`` macro iterations if that is set. It adds
  the iteration reached, the step's tallies (micro steps, the RVEs' kinetic
  energy maxima, the time spent), the quasi-Newton secants, the contact tangents the step is
  preconditioned with (preconditioner = "tangent") and the instances'
  restart files at that iteration; ``--resume`` continues the load step from
  there. The next load step's checkpoint replaces it.

Both are written inside the transaction of the result file's step, so a file
always holds a complete checkpoint.
"""

from dataclasses import dataclass, field

import numpy as np

from rvelab.errors import SetupError
from rvelab.fe2.dynamic_relaxation import DRState

GROUP, IN_STEP = "checkpoint", "in_step"


@dataclass
class StepTally:
    """What a load step has counted so far (kept across a checkpoint inside it)."""

    micro: int = 0  # micro steps (RVE-steps)
    micro_max: np.ndarray = None  # every RVE's largest kinetic energy in this load step
    micro_ok: bool = True
    micro_ratio: float = 0.0
    ratio: float = 1.0  # the scheme's convergence measure at the last iteration
    settling: bool = False  # quasi-newton, per-rve: the RVEs settle after their ramps (settle_from reached)
    lowest: float = np.inf  # settle_from: the lowest residual ratio so far in the step, and iterations since
    since_lowest: int = 0
    wall: float = 0.0  # seconds spent on the step before the current run took it up
    cpu: float = 0.0  # this rank's CPU seconds, likewise


@dataclass
class InStep:
    """The state inside load step ``step`` before its macro iteration ``iteration``."""

    step: int
    iteration: int
    state: DRState
    farm_F: np.ndarray  # the F the instances' restart files hold
    F_last: np.ndarray
    P_last: np.ndarray
    tally: StepTally
    history: list = field(default_factory=list)  # quasi-Newton (d, g) pairs
    cpu: list = field(default_factory=list)  # every rank's CPU seconds in the step
    blobs: list = field(default_factory=list)
    tangents: np.ndarray = None  # (npoints, 4, 4) the contact tangents the step is preconditioned with


def _put(g, name, value):
    if name in g:
        del g[name]
    g.create_dataset(name, data=value)


def _blobs(g, count):
    return [g[f"instance-{i}"][()].tobytes() for i in range(count)]


def _put_blobs(g, blobs):
    """The instances' restart files into group ``g`` (``instance-0`` ...), with their count."""
    g.attrs["instances"] = len(blobs)
    for i, blob in enumerate(blobs):
        g.create_dataset(f"instance-{i}", data=np.frombuffer(blob, dtype=np.uint8))


def write_step(h5, k, state, F, P, modulus, group_sizes, blobs):
    """The state after load step ``k`` into ``h5`` (the open step of the result file); drops an in-step one."""
    if GROUP in h5:
        del h5[GROUP]
    g = h5.create_group(GROUP)
    for name, value in (("d", state.d), ("v", state.v), ("F", F), ("P", P)):
        g.create_dataset(name, data=value)
    g.attrs.update(step=k, alpha=state.alpha, dt=state.dt, kinetic_max=state.kinetic_max, modulus=modulus,
                   group_sizes=list(group_sizes))
    _put_blobs(g, blobs)


def write_in_step(h5, ck):
    """:class:`InStep` ``ck`` into ``h5`` next to the checkpoint of the load step before it."""
    if GROUP not in h5:
        raise SetupError("fe2 checkpoint: an in-step checkpoint needs the checkpoint of the load step before it")
    parent = h5[GROUP]
    if int(parent.attrs["step"]) != ck.step - 1:
        raise SetupError(f"fe2 checkpoint: load step {ck.step} follows the checkpoint of load step "
                         f"{int(parent.attrs['step'])}, not of {ck.step - 1}")
    if IN_STEP in parent:
        del parent[IN_STEP]
    g = parent.create_group(IN_STEP)
    s, t = ck.state, ck.tally
    arrays = {"d": s.d, "v": s.v, "farm_F": ck.farm_F, "F_last": ck.F_last, "P_last": ck.P_last,
              "micro_max": t.micro_max, "rank_cpu": np.asarray(ck.cpu, dtype=float)}
    if s.d_prev is not None:
        arrays.update(d_prev=s.d_prev, r_prev=s.r_prev)
    if ck.tangents is not None:
        arrays.update(tangents=ck.tangents)
    if ck.history:
        arrays.update(history_d=np.array([h[0] for h in ck.history]), history_g=np.array([h[1] for h in ck.history]))
    for name, value in arrays.items():
        _put(g, name, value)
    g.attrs.update(step=ck.step, iteration=ck.iteration, alpha=s.alpha, dt=s.dt, kinetic_max=s.kinetic_max,
                   micro=t.micro, micro_ok=bool(t.micro_ok), micro_ratio=t.micro_ratio, ratio=t.ratio,
                   settling=bool(t.settling), lowest=t.lowest, since_lowest=t.since_lowest, wall=t.wall)
    _put_blobs(g, ck.blobs)


def read(path):
    """The checkpoint of ``path`` as a dict (``in_step``: an :class:`InStep` or None)."""
    import h5py

    with h5py.File(path, "r") as h5:
        if GROUP not in h5:
            raise SetupError(f"--resume: {path} has no checkpoint (no load step completed)")
        g = h5[GROUP]
        a = dict(g.attrs)
        ck = {"step": int(a["step"]), "modulus": float(a["modulus"]),
              "state": DRState(d=g["d"][()], v=g["v"][()], alpha=float(a["alpha"]), dt=float(a["dt"]),
                               kinetic_max=float(a["kinetic_max"])),
              "F": g["F"][()], "P": g["P"][()],
              "group_sizes": [int(n) for n in a["group_sizes"]] if "group_sizes" in a else None,
              "blobs": _blobs(g, int(a["instances"])), "in_step": None}
        if IN_STEP in g:
            ck["in_step"] = _read_in_step(g[IN_STEP])
    return ck


def _read_in_step(g):
    a = dict(g.attrs)
    state = DRState(d=g["d"][()], v=g["v"][()], alpha=float(a["alpha"]), dt=float(a["dt"]),
                    kinetic_max=float(a["kinetic_max"]))
    if "d_prev" in g:
        state.d_prev, state.r_prev = g["d_prev"][()], g["r_prev"][()]
    history = list(zip(g["history_d"][()], g["history_g"][()])) if "history_d" in g else []
    tally = StepTally(micro=int(a["micro"]), micro_max=g["micro_max"][()], micro_ok=bool(a["micro_ok"]),
                      micro_ratio=float(a["micro_ratio"]), ratio=float(a["ratio"]),
                      settling=bool(a.get("settling", False)), lowest=float(a.get("lowest", np.inf)),
                      since_lowest=int(a.get("since_lowest", 0)), wall=float(a["wall"]))
    return InStep(step=int(a["step"]), iteration=int(a["iteration"]), state=state, farm_F=g["farm_F"][()],
                  F_last=g["F_last"][()], P_last=g["P_last"][()], tally=tally, history=history,
                  cpu=list(g["rank_cpu"][()]), blobs=_blobs(g, int(a["instances"])),
                  tangents=g["tangents"][()] if "tangents" in g else None)
