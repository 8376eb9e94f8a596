"""The kinds of particles an RVE holds, and how LAMMPS reads each.

* ``atom``: point atoms, ``atom_style atomic`` (crystals);
* ``sphere``: discs (2D) and spheres (3D), ``atom_style sphere``;
* ``ellipse``: 2D elliptical grains, ``atom_style bpm/sphere`` (radius = the
  bounding radius a, the particle's own orientation quaternion) with the
  semi-axes (a, b) in the per-atom array ``d2_ellipse`` and the initial
  orientation (radians) in ``d_theta``, both from the data file's ``Ellipses``
  section (``id a b theta``), held by the fix :data:`ELLIPSE_FIX`. LAMMPS
  resets the quaternions when it reads the atoms, so they are set from
  ``d_theta`` after ``read_data``; a restart file keeps them.

The data file says its kind (``Atoms # <style>`` and an ``Ellipses`` section),
a restart file by its atom style.
"""

from pathlib import Path

from rvelab.errors import SetupError

KINDS = ("atom", "sphere", "ellipse")
ATOM_STYLE = {"atom": "atomic", "sphere": "sphere", "ellipse": "bpm/sphere"}
ELLIPSE_FIX = "rvelab_ellipse"
ELLIPSE_SECTION = "Ellipses"
_PROPERTY = f"fix {ELLIPSE_FIX} all property/atom d2_ellipse 2 d_theta ghost yes"


def data_kind(path, default="atom"):
    """The particle kind of a LAMMPS data file (``default`` if its Atoms header names no style)."""
    style, ellipses = None, False
    with open(path) as fh:
        for line in fh:
            s = line.strip()
            if s.startswith("Atoms"):
                style = s.partition("#")[2].strip() or None
            elif s == ELLIPSE_SECTION:
                ellipses = True
    if ellipses:
        return "ellipse"
    if style is None:
        return default
    if style == "atomic":
        return "atom"
    if style == "sphere":
        return "sphere"
    raise SetupError(f"data file {Path(path)}: atom style {style!r} is not one rvelab reads "
                     f"(allowed: {', '.join(ATOM_STYLE.values())})")


def read_data_commands(kind, data):
    """LAMMPS lines from ``atom_style`` to a read and oriented data file of ``kind``
    (the box boundaries go between them: give them in ``boundary``)."""
    if kind not in KINDS:
        raise SetupError(f"particle kind must be one of {', '.join(KINDS)}, got {kind!r}")
    head = [f"atom_style {ATOM_STYLE[kind]}", "atom_modify map array"]
    if kind != "ellipse":
        return head, [f"read_data {data}"]
    return head, [_PROPERTY, f"read_data {data} fix {ELLIPSE_FIX} NULL {ELLIPSE_SECTION}",
                  "variable rvelab_theta atom d_theta*180.0/PI",
                  "set group all quat 0 0 1 v_rvelab_theta",
                  "variable rvelab_theta delete"]


def restart_kind(lmp):
    """The particle kind of a LAMMPS instance (e.g. after ``read_restart``), from its atom style."""
    style = lmp.extract_global("atom_style")
    for kind, s in ATOM_STYLE.items():
        if style == s:
            return kind
    return "atom"


def after_restart_commands(kind):
    """Lines after ``read_restart`` that bring back what the restart file keeps per atom only
    for a fix of the same ID: the ellipses' semi-axes."""
    return [_PROPERTY] if kind == "ellipse" else []
