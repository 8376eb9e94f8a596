"""RVEs to and from :class:`ase.Atoms` (the ``ase`` extra; imported only here, when called).

:func:`to_ase` stores the frame with the atoms, so :func:`from_ase` gives the
same RVE back, also through a file: ``ase.io.write(path, to_ase(rve),
format="extxyz")`` then ``from_ase(ase.io.read(path))`` gives the RVE with its
per-atom numbers rounded to the 8 decimals of the extxyz columns (positions,
radii, area vectors, masses: 5e-9 absolute) and everything else exact.
:func:`from_ase` also builds RVEs from plain ASE structures:

* a periodic structure (``pbc`` all True, or True, True, False with z = 0 for
  2D) is cut into an RVE whose + faces are copies of its - faces
  (:mod:`rvelab.builders.periodic_cut`): a crystal if it has no ``radii``
  array (the frame is the atoms on the cell faces through the first atom), a
  granular packing if it has one (the frame is the particles the cell
  boundary crosses);
* a non-periodic block of atoms becomes a crystal RVE whose frame is its
  surface layer (:func:`rvelab.builders.crystal.crystal_block`).
"""

import json
from urllib.parse import quote, unquote

import numpy as np

from rvelab.builders.crystal import crystal_block
from rvelab.builders.granular import Packing, granular_rve
from rvelab.builders.periodic_cut import cut_periodic, periodic_links
from rvelab.builders.rve import RVE
from rvelab.builders.surface import area_vectors, cell_surface, enclosed_volume
from rvelab.errors import SetupError
from rvelab.extras import require
from rvelab.frame import Frame, RVEInfo

_PREFIX = "rvelab_"
#: characters of the summary's JSON text kept as they are; the others (``%``, ``\\``, non-ASCII)
#: are %-escaped, because ASE's extxyz reader drops the backslashes of JSON string escapes
_SAFE = "".join(chr(c) for c in range(32, 127) if chr(c) not in "%\\")


def to_ase(rve):
    """The RVE as an :class:`ase.Atoms` with its frame.

    Arrays: ``rvelab_frame`` (1 for frame atoms), ``rvelab_area`` (A_q, zero off
    the frame), ``radii`` (granular), ``masses``. ``info``: ``rvelab_dimension``,
    ``rvelab_volume``, ``rvelab_origin`` (3 floats), ``rvelab_density``,
    ``rvelab_periodic``, ``rvelab_links`` and ``rvelab_facets`` (the tags as
    flat int arrays, rows of 2 and of ``dimension``; left out when there are
    none) and ``rvelab_summary`` (the builder's summary entries as %-escaped
    JSON text). Every entry is a number, a flat array or a string, so it
    survives ``ase.io`` in extxyz. The cell is the periodic cell (zero for a
    circular RVE); ``pbc`` is False: the RVE is an island.
    """
    Atoms = require("ase", "converting an RVE to ase.Atoms", "ase").Atoms

    n = rve.natoms
    cell = np.zeros((3, 3)) if rve.cell is None else np.asarray(rve.cell, dtype=float)
    atoms = Atoms(numbers=np.full(n, 0), positions=rve.positions, cell=cell, pbc=False,
                  masses=np.full(n, float(rve.mass)))
    fr = rve.frame
    flag = np.zeros(n, dtype=int)
    flag[fr.tags - 1] = 1
    atoms.set_array(_PREFIX + "frame", flag)
    area = np.zeros((n, 3))
    if fr.area is not None:
        area[fr.tags - 1] = fr.area
    atoms.set_array(_PREFIX + "area", area)
    if rve.radii is not None:
        atoms.set_array("radii", np.asarray(rve.radii, dtype=float))
    r0 = fr.rves[0]
    atoms.info.update({
        _PREFIX + "dimension": int(rve.dimension),
        _PREFIX + "volume": float(r0.volume),
        _PREFIX + "origin": np.asarray(r0.origin, dtype=float),
        _PREFIX + "density": float(rve.density),
        _PREFIX + "periodic": rve.cell is not None,
    })
    # extxyz writes an empty array as an empty value, which swallows the next entry
    for key, tags in (("links", fr.links), ("facets", fr.facets)):
        if len(tags):
            atoms.info[_PREFIX + key] = np.asarray(tags, dtype=np.int64).reshape(-1)
    atoms.info[_PREFIX + "summary"] = quote(json.dumps(dict(rve.info)), safe=_SAFE)
    return atoms


def from_ase(atoms, *, dimension=None, thickness=0.0, density=1.0, builder="from_ase"):
    """An RVE from an :class:`ase.Atoms`.

    Parameters
    ----------
    atoms : ase.Atoms
        An RVE written by :func:`to_ase`, a periodic crystal or packing, or a
        non-periodic crystal block (one species: the data file has one atom type).
    dimension : int, optional
        2 or 3; default 2 if ``pbc`` is (True, True, False) and every z is equal, else 3.
    thickness : float
        Frame layer width for a non-periodic block (length units).
    density : float
        Particle density for granular data files.

    Returns
    -------
    RVE
    """
    if (_PREFIX + "frame") in atoms.arrays:
        return _rve_back(atoms)
    pos = atoms.get_positions()
    pbc = np.asarray(atoms.pbc, dtype=bool)
    if dimension is None:
        dimension = 2 if (tuple(pbc) == (True, True, False) and np.ptp(pos[:, 2]) == 0.0) else 3
    if dimension not in (2, 3):
        raise SetupError(f"{builder}: dimension must be 2 or 3, got {dimension}")
    masses = atoms.get_masses()
    if len(np.unique(atoms.numbers)) > 1:
        raise SetupError(f"{builder}: one species only (the data file has one atom type), got "
                         f"{sorted(set(atoms.get_chemical_symbols()))}")
    mass = float(masses[0]) if len(masses) and masses[0] > 0 else 1.0
    x = pos.copy()
    if dimension == 2:
        x[:, 2] = 0.0
    if np.all(pbc[:dimension]):
        cell = np.array(atoms.cell.array, dtype=float)
        if dimension == 2:
            cell[2] = [0.0, 0.0, 1.0]
        if abs(np.linalg.det(cell[:dimension, :dimension])) == 0.0:
            raise SetupError(f"{builder}: periodic atoms need a cell of nonzero volume")
        if "radii" in atoms.arrays:
            packing = Packing(positions=x, radii=np.asarray(atoms.arrays["radii"], dtype=float), cell=cell,
                              lo=np.zeros(3), dimension=dimension, seed=-1, info={"source": "ase"})
            return granular_rve(packing, density=density, info={"builder": builder})
        return periodic_crystal(x, cell, dimension, mass=mass, builder=builder)
    if np.any(pbc[:dimension]):
        raise SetupError(f"{builder}: pbc must be all True (periodic) or all False (a block) in the "
                         f"first {dimension} directions, got {pbc.tolist()}")
    return crystal_block(x, dimension, thickness=thickness, builder=builder, mass=mass)


def periodic_crystal(positions, cell, dimension, *, mass=1.0, builder="periodic_crystal", tol=1e-8):
    """Cut a periodic crystal into an RVE: faces through the first atom, + faces copied.

    Atoms within ``tol`` (relative) of a cell face through ``positions[0]`` are
    on the face; an fcc crystal of n^3 cells gives :func:`fcc_cube`'s counts.
    """
    x = np.asarray(positions, dtype=float)
    d = dimension
    lo = x[0].copy()
    inv = np.linalg.inv(cell[:d, :d])
    s = (x[:, :d] - lo[:d]) @ inv
    s -= np.floor(s)
    s[np.abs(s - 1.0) < tol] = 0.0
    faces = np.abs(s) < tol
    if len(np.unique(np.round(s, 9), axis=0)) != len(s):
        raise SetupError(f"{builder}: two atoms coincide modulo the cell")
    cut = cut_periodic(x, cell, faces, s, d)
    fidx = np.nonzero(cut.frame)[0]
    facets = cell_surface(cut.t[fidx], d)
    xf = cut.positions[fidx]
    tags = fidx + 1
    links, unlinked = periodic_links(cut.t[fidx], tags)
    origin = np.zeros(3)
    origin[:d] = lo[:d] + 0.5 * cell[:d, :d].sum(axis=0)
    fr = Frame(d, [RVEInfo(volume=enclosed_volume(xf, facets, d), origin=tuple(origin),
                           tag_range=(1, len(cut.positions)))],
               tags=tags, area=area_vectors(xf, facets), links=links, facets=tags[facets])
    info = {"builder": builder, "n_periodic": int(len(x)), "unlinked_frame_atoms": int(len(unlinked))}
    return RVE(positions=cut.positions, dimension=d, frame=fr, cell=np.asarray(cell, float).copy(),
               mass=mass, info=info)


def _rve_back(atoms):
    """The RVE stored by :func:`to_ase` (also its earlier form: links, facets as
    lists of rows, origin as a list, the summary as a dict)."""
    info = atoms.info
    n = len(atoms)
    d = int(info[_PREFIX + "dimension"])
    flag = atoms.arrays[_PREFIX + "frame"].astype(bool)
    tags = np.nonzero(flag)[0] + 1
    area = atoms.arrays[_PREFIX + "area"][flag]
    links, facets = (np.asarray(info.get(_PREFIX + key, []), dtype=np.int64).reshape(-1, k)
                     for key, k in (("links", 2), ("facets", d)))
    origin = tuple(float(c) for c in np.asarray(info[_PREFIX + "origin"], dtype=float))
    fr = Frame(d, [RVEInfo(volume=float(info[_PREFIX + "volume"]), origin=origin, tag_range=(1, n))],
               tags=tags, area=area, links=links, facets=facets)
    cell = np.array(atoms.cell.array, dtype=float) if info.get(_PREFIX + "periodic", True) else None
    radii = atoms.arrays["radii"].astype(float) if "radii" in atoms.arrays else None
    summary = info.get(_PREFIX + "summary", {})
    if isinstance(summary, str):
        summary = json.loads(unquote(summary))
    masses = atoms.get_masses()
    return RVE(positions=atoms.get_positions(), dimension=d, frame=fr, cell=cell, radii=radii,
               density=float(info.get(_PREFIX + "density", 1.0)),
               mass=float(masses[0]) if n else 1.0, info=dict(summary))
