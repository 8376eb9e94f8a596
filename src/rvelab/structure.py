"""What happens inside an atomistic RVE: site energies, centrosymmetry and fluctuations, read with MDAnalysis.

An atomistic scene with ``[output] dump_every`` writes ``<out>.work/<C>.lammpstrj``
(LAMMPS ``dump custom``, readable by OVITO and MDAnalysis) with, per atom, the
instantaneous site energy U_i (``c_rvelab_pe``), the centrosymmetry parameter
p = sum_pairs |r_i + r_i'|^2 of Kelchner, Plimpton & Hamilton (``c_rvelab_cs``;
0 in a perfect lattice, about a^2/2 at a stacking fault in fcc, large at a
surface) and the position and site energy averaged over the sampling window
before the dump (``f_rvelab_avg[1..4]``, :func:`rvelab.scene_rve.atomistic_dump_computes`).

The analyses follow MDAnalysis's ``AnalysisBase`` contract (``run()`` returns
the analysis, results in ``.results``):

* :class:`SiteEnergies`: the averaged site energies of every frame, and where the
  defect is: the centre of the ``n`` interior atoms whose averaged site energy
  deviates most from the interior median (the thesis's Figs. 83/86 mark the
  defects by their site energies);
* :class:`Fluctuations`: w = x - F X per atom from the averaged positions, the
  F of each frame's load step and the reference positions X (Fig. 90b shows
  |w_x| + |w_y|).

``dump_frames(result)`` pairs each dump frame with its load step: the first two
frames are the start (step 0) and the end of the equilibration; frame k + 2 is
the end of load step k when ``dump_every`` is a load step's length.
"""

import json
from pathlib import Path

import numpy as np

from rvelab.extras import require
from rvelab.errors import SetupError

PE, CS = "c_rvelab_pe", "c_rvelab_cs"
AVERAGED = ("f_rvelab_avg[1]", "f_rvelab_avg[2]", "f_rvelab_avg[3]", "f_rvelab_avg[4]")


def dump_path(work, constraint):
    """The dump a run writes for ``constraint`` into its work directory."""
    return Path(work) / f"{constraint}.lammpstrj"


def trajectory(path):
    """The MDAnalysis Universe of a LAMMPS dump, its extra per-atom columns in each ``ts.data``."""
    import warnings

    mda = require("MDAnalysis", "structure analysis of atomistic dumps", "md")
    path = Path(path)
    if not path.is_file():
        raise SetupError(f"structure analysis: no dump {path} (the scene needs [output] dump_every > 0)")
    with warnings.catch_warnings():  # a dump has no masses and no time step: neither is used here
        warnings.simplefilter("ignore", UserWarning)
        # dt = 1: frames count dumps, not time (dump_frames maps them to load steps)
        return mda.Universe(str(path), format="LAMMPSDUMP", topology_format="LAMMPSDUMP",
                            additional_columns=True, dt=1.0)


def interior(work, universe):
    """Boolean mask (over the Universe's atoms, sorted by id) of the atoms that are not frame atoms."""
    from rvelab.frame import Frame

    frame = Frame.read(Path(work) / "rve.frame")
    return ~np.isin(universe.atoms.ids, frame.tags)


def read_data_positions(data):
    """(ids, (N, 3) positions) of the Atoms section of an ``atom_style atomic`` data file."""
    lines = Path(data).read_text().splitlines()
    start = next(k for k, line in enumerate(lines) if line.split("#")[0].strip() == "Atoms")
    ids, pos = [], []
    for line in lines[start + 1:]:
        words = line.split("#")[0].split()
        if not words:
            if ids:
                break
            continue
        if not words[0].lstrip("-").isdigit():
            break
        ids.append(int(words[0]))
        pos.append([float(w) for w in words[2:5]])
    return np.array(ids), np.array(pos)


def reference_positions(work, universe):
    """(N, 3) reference positions X of the Universe's atoms from ``work/rve.data``."""
    ids, x = read_data_positions(Path(work) / "rve.data")
    where = {int(i): k for k, i in enumerate(ids)}
    return x[[where[int(i)] for i in universe.atoms.ids]]


def _analysis_base():
    return require("MDAnalysis.analysis.base", "structure analysis of atomistic dumps", "md").AnalysisBase


def _site_energies_class():
    class SiteEnergies(_analysis_base()):
        """Averaged site energies per frame and the defect's position (module docstring)."""

        def __init__(self, universe, interior_mask, n=3, **kwargs):
            super().__init__(universe.trajectory, **kwargs)
            self.universe, self.mask, self.n = universe, np.asarray(interior_mask, dtype=bool), int(n)

        def _prepare(self):
            self.results.energies, self.results.centre, self.results.deviation = [], [], []

        def _single_frame(self):
            ts = self._ts
            u = np.asarray(ts.data[AVERAGED[3]], dtype=float)
            x = np.stack([ts.data[k] for k in AVERAGED[:3]], axis=1).astype(float)
            inner = np.flatnonzero(self.mask)
            dev = u[inner] - np.median(u[inner])
            pick = inner[np.argsort(-np.abs(dev))[: self.n]]
            self.results.energies.append(u)
            self.results.centre.append(x[pick].mean(axis=0))
            self.results.deviation.append(float(np.abs(dev).max()))

        def _conclude(self):
            for key in ("energies", "centre", "deviation"):
                self.results[key] = np.asarray(self.results[key])

    return SiteEnergies


def site_energies(universe, interior_mask, n=3):
    """:class:`SiteEnergies` run over every frame (``.results.energies``, ``.centre``, ``.deviation``)."""
    return _site_energies_class()(universe, interior_mask, n).run()


def fluctuations(universe, reference, F_of_frame):
    """(frames, N, 3) w = x_avg - F X for every frame; ``F_of_frame``: (frames, 3, 3) deformation gradients.

    The reference positions are taken relative to their centroid and the averaged positions relative to
    theirs, so a rigid drift of the RVE is not a fluctuation.
    """
    X = np.asarray(reference, dtype=float)
    X = X - X.mean(axis=0)
    out = []
    for ts, F in zip(universe.trajectory, F_of_frame):
        x = np.stack([ts.data[k] for k in AVERAGED[:3]], axis=1).astype(float)
        out.append(x - x.mean(axis=0) - X @ np.asarray(F).T)
    return np.asarray(out)


def dump_frames(result, constraint, n_frames):
    """The load step of each dump frame (-1: before the load path) from the result file's scene."""
    import tomllib

    import h5py

    with h5py.File(result, "r") as h5:
        scene = tomllib.loads(h5.attrs["scene"])
        n_steps = len(h5[constraint]["F"])
    md, every = scene["md"], scene["output"]["dump_every"]
    per_step = md["relax_steps"] + md["average_steps"]
    equil = md.get("equilibration", 1000)
    steps = np.arange(n_frames) * every
    k = (steps - equil) // per_step - 1  # step 0 is F = 1 after the equilibration
    return np.where(steps <= equil, -1, np.minimum(k, n_steps - 1))


def summary(work):
    """The RVE summary written beside the run (``summary.json``)."""
    return json.loads((Path(work) / "summary.json").read_text())


def nearest_neighbour_bonds(X, spacing, tol=0.15):
    """(B, 2) index pairs of atoms closer than (1 + tol) ``spacing`` in the reference positions X."""
    from scipy.spatial import cKDTree

    return cKDTree(np.asarray(X, dtype=float)).query_pairs((1 + tol) * spacing, output_type="ndarray")


def bond_lengths(universe, bonds):
    """(frames, B) lengths of ``bonds`` from each frame's window-averaged positions."""
    out = []
    for ts in universe.trajectory:
        x = np.stack([ts.data[k] for k in AVERAGED[:3]], axis=1).astype(float)
        out.append(np.linalg.norm(x[bonds[:, 0]] - x[bonds[:, 1]], axis=1))
    return np.asarray(out)


def first_broken(lengths, spacing, factor=1.5):
    """Bond indices ordered by the frame at which each first exceeds ``factor`` x ``spacing``
    (bonds that never break left out), and those frames."""
    broken = lengths > factor * spacing
    ever = np.flatnonzero(broken.any(axis=0))
    first = broken[:, ever].argmax(axis=0)
    order = np.lexsort((-lengths[-1, ever], first))  # earliest first; of equal frames the most stretched
    return ever[order], first[order]


def pair_force(potential):
    """f(r) (eV/Å, repulsion positive) of a scene's ``lj/cut`` or ``morse`` ``[potential]``."""
    style, c = potential["style"], [float(v) for v in potential.get("coeffs", [])]
    if style == "lj/cut":
        eps, sig = c
        return lambda r: 24 * eps / r * (2 * (sig / r) ** 12 - (sig / r) ** 6)
    if style == "morse":
        d0, alpha, r0 = c
        return lambda r: 2 * alpha * d0 * (np.exp(-2 * alpha * (r - r0)) - np.exp(-alpha * (r - r0)))
    raise SetupError(f"structure analysis: pair forces need an lj/cut or morse potential, got {style!r}")
