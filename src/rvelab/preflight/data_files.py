"""What the preflight reads of a scene's ``[build] data`` and ``frame`` files.

The frame file (its links and area vectors against ``[constraints] run``) and
of the LAMMPS data file only what the checks need: the atom count, masses and
radii, each positive and finite, and no two atoms at one place (each named
with its file and line); LAMMPS reads the file itself later and names its
other errors.
"""

import numpy as np

from rvelab.errors import SetupError


def data_files_summary(scene, parts, fail):
    """Dimension, atom count and description of a scene's ``[build] data`` + ``frame`` (masses into parts)."""
    from rvelab.frame import Frame

    b = scene["build"]
    data, frame = scene.resolve(b["data"]), scene.resolve(b["frame"])
    for key, f in (("data", data), ("frame", frame)):
        if not f.is_file():
            fail(f"[build] {key} file {f} not found")
    try:
        fr = Frame.read(frame)
    except SetupError as err:
        fail(f"[build] frame: {err}")
    runs = scene["constraints"]["run"] if scene.has("constraints") else ["P"]
    if "P" in runs and not len(fr.links):
        fail(f"[constraints] run: P needs a frame with periodic links, but [build] frame {frame} has none")
    if "S" in runs and fr.area is None:
        fail(f"[constraints] run: S needs the area vectors of the frame atoms, but [build] frame {frame} "
             f"has none (columns Ax Ay Az of 'Frame Atoms')")
    natoms, masses, radii, by_tag = _read_data_summary(data, fail)
    parts.frame = fr
    if by_tag and all(int(t) in by_tag for t in fr.tags):
        parts.frame_masses = np.array([by_tag[int(t)] for t in fr.tags])
    if radii is not None and len(radii):
        parts.r_min, parts.r_mean = float(radii.min()), float(radii.mean())
    if masses is not None and len(masses):
        parts.m_min, parts.m_max = float(masses.min()), float(masses.max())
    return fr.dimension, natoms, f"data {data} and frame {frame} ({len(fr.tags)} frame atoms)"


def _read_data_summary(path, fail):
    """Atom count, masses, radii (granular) and tag -> mass of a LAMMPS data file.

    Only what the checks need: the ``N atoms`` header line (required), the
    ``Masses`` section and the ``Atoms`` rows (``atom_style sphere``: ``id type
    diameter density x y z``; ``bpm/sphere`` ellipses: ``id mol type diameter
    density x y z`` with the minor radii of the ``Ellipses`` section as the
    radii; ``atomic``: ``id type x y z``). What cannot be read is None; LAMMPS
    reads the file itself later and names its errors.
    """
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
        lines = raw.decode("utf-8").splitlines()
    except OSError as err:
        fail(f"[build] data file {path}: cannot read it ({err.strerror})")
    except UnicodeDecodeError:
        fail(f"[build] data file {path}: not a text file (a LAMMPS data file is text)")
    natoms = None
    for line in lines[1:]:
        words = line.split("#", 1)[0].split()
        if len(words) == 2 and words[1] == "atoms":
            try:
                natoms = int(words[0])
            except ValueError:
                break
            break
        if words and words[0] in ("Atoms", "Masses", "Velocities"):
            break
    if natoms is None or natoms < 1:
        fail(f"[build] data file {path}: no 'N atoms' line (N >= 1) in its header: not a LAMMPS data file")
    masses, radii, by_tag = None, None, None
    where = f"[build] data file {path}"
    try:
        section, style, type_mass, sphere, atomic, minor, places = None, "", {}, [], [], [], {}
        for number, line in enumerate(lines[1:], start=2):
            words = line.split("#", 1)[0].split()
            if not words:
                continue
            if words[0] in ("Atoms", "Masses", "Velocities", "Bonds", "Angles", "Ellipses"):
                section = words[0]
                if section == "Atoms":
                    style = (line.split("#", 1)[1].split() or [""])[0] if "#" in line else ""
                continue
            at = f"{where}, line {number}"
            if section == "Masses":
                type_mass[int(words[0])] = _positive(float(words[1]), f"{at}: type {words[0]}'s mass", fail)
            elif section == "Atoms" and (style == "sphere" or (not style and len(words) >= 7)):
                sphere.append((int(words[0]), _positive(float(words[2]), f"{at}: atom {words[0]}'s diameter", fail),
                               _positive(float(words[3]), f"{at}: atom {words[0]}'s density", fail)))
                _one_place(places, words[0], words[4:7], at, fail)
            elif section == "Atoms" and style == "bpm/sphere":
                sphere.append((int(words[0]), _positive(float(words[3]), f"{at}: atom {words[0]}'s diameter", fail),
                               _positive(float(words[4]), f"{at}: atom {words[0]}'s density", fail)))
                _one_place(places, words[0], words[5:8], at, fail)
            elif section == "Ellipses":
                for k, name in ((1, "a"), (2, "b")):
                    _positive(float(words[k]), f"{at}: ellipse {words[0]}'s {name} semi-axis", fail)
                minor.append(float(words[2]))
            elif section == "Atoms" and style in ("", "atomic"):
                atomic.append((int(words[0]), int(words[1])))
                _one_place(places, words[0], words[2:5], at, fail)
        if sphere:
            tags, diameter, density = (np.array(c) for c in zip(*sphere))
            radii = 0.5 * diameter
            masses = density * 4 / 3 * np.pi * radii ** 3  # how LAMMPS turns the density into a mass
            by_tag = dict(zip(tags.tolist(), masses.tolist()))
            if minor:  # ellipses: the contact stiffness and time step go with the minor radii
                radii = np.array(minor)
        elif type_mass:
            masses = np.array(list(type_mass.values()))
            by_tag = {tag: type_mass[t] for tag, t in atomic}
    except (ValueError, IndexError, KeyError):
        masses, radii, by_tag = None, None, None  # LAMMPS will say what is wrong with the file
    return natoms, masses, radii, by_tag


def _positive(value, what, fail):
    """``value`` if it is positive and finite; else ``fail`` names ``what`` (file, line, atom) and the value."""
    if not (np.isfinite(value) and value > 0):
        fail(f"{what} is {value:g}; every particle needs a positive finite value")
    return value


def _one_place(places, tag, xyz, at, fail):
    """Record atom ``tag`` at the position ``xyz`` (its words); ``fail`` if another atom is there already."""
    key = tuple(float(w) for w in xyz)
    if key in places:
        fail(f"{at}: atom {tag} is at the position of atom {places[key][0]} (line {places[key][1]}), "
             f"({', '.join(xyz)}); two particles cannot share a place")
    places[key] = (tag, at.rsplit("line ", 1)[1])
