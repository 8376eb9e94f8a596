"""Writing an RVE: LAMMPS data file, frame file and ``summary.json``.

Numbers are written with ``repr`` (shortest round-trip form), so the same RVE
always gives byte-identical files.
"""

import json
from pathlib import Path

import numpy as np

from rvelab.errors import SetupError

DATA_NAME, FRAME_NAME, SUMMARY_NAME = "rve.data", "rve.frame", "summary.json"
COUNTED_ONCE_NAME = "counted_once.lammps"  # the exclusions of :mod:`rvelab.builders.counted_once`


def _f(v):
    return repr(float(v))


def write_data(rve, path, comment=None, box=None, surface_type=False):
    """LAMMPS data file of an RVE for a non-periodic (shrink-wrapped) box.

    Granular RVEs (with radii) use ``atom_style sphere`` (``id type diameter
    density x y z``); ellipses ``atom_style bpm/sphere`` (``id mol type
    diameter density x y z``, diameter 2a, and the density column
    mass / (4/3 pi a^3) because that is how LAMMPS turns it into a mass, so
    that mass = density pi a b) with an ``Ellipses`` section ``id a b theta``;
    crystals use ``atom_style atomic`` with one mass. In 2D
    z = 0 and the z bounds straddle 0 (read it with ``dimension 2`` and
    ``boundary s s p``); in 3D read it with ``boundary s s s``. ``box``
    ((xlo, xhi), (ylo, yhi)[, (zlo, zhi)]) gives the box instead (a periodic one).
    ``surface_type`` (crystals): the frame atoms get atom type 2, the same mass
    (the surface element of :mod:`rvelab.potentials.surface`).
    """
    x = np.asarray(rve.positions, dtype=float)
    sphere = rve.radii is not None
    kind = "granular" if sphere else "crystal"
    comment = comment or f"rvelab {kind} RVE ({rve.info.get('builder', 'rve')}), {len(x)} atoms"
    lo, hi = x.min(axis=0), x.max(axis=0)
    ext = float(np.max(hi - lo)) or 1.0
    pad = max(0.05 * ext, 2.0 * float(np.max(rve.radii)) if sphere else 0.0)
    types = np.ones(len(x), dtype=int)
    if surface_type:
        if sphere:
            raise ValueError("write_data: surface_type is for crystal RVEs (atom_style atomic)")
        types[np.asarray(rve.frame.tags, dtype=int) - 1] = 2
    lines = [comment, "", f"{len(x)} atoms", f"{types.max()} atom types", ""]
    for d, name in enumerate("xyz"):
        if box is not None and d < len(box):
            lines.append(f"{_f(box[d][0])} {_f(box[d][1])} {name}lo {name}hi")
        elif d == 2 and rve.dimension == 2:
            half = max(pad, 0.5)
            lines.append(f"{_f(-half)} {_f(half)} zlo zhi")
        else:
            lines.append(f"{_f(lo[d] - pad)} {_f(hi[d] + pad)} {name}lo {name}hi")
    if rve.particles == "ellipse":
        ab, th = np.asarray(rve.semi_axes, float), np.asarray(rve.orientations, float)
        lines += ["", "Atoms # bpm/sphere", ""]
        rho = rve.density * np.pi * ab[:, 0] * ab[:, 1] / (4.0 / 3.0 * np.pi * ab[:, 0] ** 3)
        lines += [f"{i + 1} 0 1 {_f(2.0 * a[0])} {_f(q)} {_f(p[0])} {_f(p[1])} {_f(p[2])}"
                  for i, (a, q, p) in enumerate(zip(ab, rho, x))]
        lines += ["", "Ellipses", ""]
        lines += [f"{i + 1} {_f(a[0])} {_f(a[1])} {_f(t)}" for i, (a, t) in enumerate(zip(ab, th))]
    elif sphere:
        lines += ["", "Atoms # sphere", ""]
        lines += [f"{i + 1} 1 {_f(2.0 * r)} {_f(rve.density)} {_f(p[0])} {_f(p[1])} {_f(p[2])}"
                  for i, (r, p) in enumerate(zip(rve.radii, x))]
    else:
        lines += ["", "Masses", ""] + [f"{t} {_f(rve.mass)}" for t in range(1, types.max() + 1)]
        lines += ["", "Atoms # atomic", ""]
        lines += [f"{i + 1} {t} {_f(p[0])} {_f(p[1])} {_f(p[2])}" for i, (t, p) in enumerate(zip(types, x))]
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")


def summary(rve):
    """Counts, volume and parameters of an RVE (the content of ``summary.json``)."""
    fr = rve.frame
    info = dict(rve.info)
    out = {
        "builder": info.pop("builder", None),
        "kind": "granular" if rve.radii is not None else "crystal",
        "particles": rve.particles,
        "dimension": rve.dimension,
        "atoms": int(rve.natoms),
        "frame": int(len(fr.tags)),
        "links": int(len(fr.links)),
        "linked_frame_atoms": int(len(np.unique(fr.links))) if len(fr.links) else 0,
        "facets": int(len(fr.facets)),
        "volume": float(fr.rves[0].volume),
        "origin": [float(c) for c in fr.rves[0].origin],
        "cell": None if rve.cell is None else np.asarray(rve.cell, float)[: rve.dimension, : rve.dimension].tolist(),
    }
    if fr.area is not None:
        out["surface_atoms"] = int(np.count_nonzero(np.any(fr.area != 0.0, axis=1)))
    out.update(info)
    out["files"] = {"data": DATA_NAME, "frame": FRAME_NAME}
    return out


def _write_counted_once(rve, out, s):
    """``counted_once.lammps`` of a periodic cut, named in the summary; for an RVE whose links are
    no cell translates the summary says why there is none."""
    from rvelab.builders.counted_once import rve_exclusions

    (out / COUNTED_ONCE_NAME).unlink(missing_ok=True)
    if rve.cell is None or not len(rve.frame.links):
        return
    try:
        lines = rve_exclusions(rve)
    except SetupError as exc:
        s["counted_once"] = f"none: {exc}"
        return
    (out / COUNTED_ONCE_NAME).write_text(
        "\n".join(["# rvelab: each physical pair once (rvelab.builders.counted_once)"] + lines) + "\n")
    s["files"]["counted_once"] = COUNTED_ONCE_NAME


def write_rve(rve, out):
    """Write ``rve.data``, ``rve.frame`` and ``summary.json`` into directory ``out``, and for a
    periodic cut ``counted_once.lammps`` (the pairs it holds twice, :mod:`rvelab.builders.counted_once`).

    Returns
    -------
    dict
        The summary.
    """
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise SetupError(f"write_rve: cannot create output directory {out}: {exc}") from exc
    write_data(rve, out / DATA_NAME)
    rve.frame.write(out / FRAME_NAME)
    s = summary(rve)
    _write_counted_once(rve, out, s)
    with open(out / SUMMARY_NAME, "w") as fh:
        json.dump(s, fh, indent=2, sort_keys=False)
        fh.write("\n")
    return s
