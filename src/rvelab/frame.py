"""Frame files: which atoms form the boundary frame of each RVE.

The format (``doc/frame_file.md``) is read by the C++ fixes, which refuse a
bad frame with its line number; this module writes it and reads it back for
analysis. Tags are LAMMPS atom IDs; RVE indices are 0-based here and 1-based
in the file.
"""

from dataclasses import dataclass, field

import numpy as np

from rvelab.errors import SetupError

TITLE = "rvelab frame file"


@dataclass
class RVEInfo:
    """One RVE: reference volume |V| (area in 2D), origin O, and its atom-tag range."""

    volume: float
    origin: tuple = (0.0, 0.0, 0.0)
    tag_range: tuple = (1, 1)


@dataclass
class Frame:
    """Frame atoms, periodic links and closed frame surface of one or more RVEs.

    Attributes
    ----------
    dimension : int
        2 or 3.
    rves : list of RVEInfo
    tags : (M,) int array
        Tags of the frame atoms.
    rve : (M,) int array
        0-based RVE index of each frame atom.
    area : (M, 3) float array or None
        Area vectors A_q (needed by the traction constraint only).
    links : (L, 2) int array
        Periodic links ``tag_minus tag_plus``.
    facets : (Fc, dimension) int array
        Frame surface: triangles (3D) or segments (2D) of frame-atom tags.
    facet_rve : (Fc,) int array
        0-based RVE index of each facet.
    """

    dimension: int
    rves: list
    tags: np.ndarray
    rve: np.ndarray = None
    area: np.ndarray = None
    links: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=int))
    facets: np.ndarray = None
    facet_rve: np.ndarray = None

    def __post_init__(self):
        if self.dimension not in (2, 3):
            raise SetupError(f"Frame: dimension must be 2 or 3, got {self.dimension}")
        self.tags = np.asarray(self.tags, dtype=np.int64).reshape(-1)
        m = len(self.tags)
        self.rve = np.zeros(m, dtype=int) if self.rve is None else np.asarray(self.rve, dtype=int)
        self.links = np.asarray(self.links, dtype=np.int64).reshape(-1, 2)
        if self.facets is None:
            self.facets = np.zeros((0, self.dimension), dtype=np.int64)
        self.facets = np.asarray(self.facets, dtype=np.int64).reshape(-1, self.dimension)
        if self.facet_rve is None:
            self.facet_rve = np.zeros(len(self.facets), dtype=int)
        if self.area is not None:
            self.area = np.asarray(self.area, dtype=float).reshape(m, 3)
        if self.rve.shape != (m,):
            raise SetupError(f"Frame: rve must have one entry per tag ({m}), got {self.rve.shape}")
        if m and (self.rve.min() < 0 or self.rve.max() >= len(self.rves)):
            raise SetupError(f"Frame: rve indices must be in 0..{len(self.rves) - 1}")

    def write(self, path):
        """Write the frame file read by the rve fixes."""
        lines = [f"{TITLE} (format 1)", "", f"{self.dimension} dimension", f"{len(self.rves)} rves",
                 f"{len(self.tags)} frame atoms"]
        if len(self.links):
            lines.append(f"{len(self.links)} links")
        if len(self.facets):
            lines.append(f"{len(self.facets)} facets")
        lines += ["", "RVEs", "", "# id volume ox oy oz tag_lo tag_hi"]
        for k, r in enumerate(self.rves):
            o = [repr(float(c)) for c in r.origin]
            lines.append(f"{k + 1} {float(r.volume)!r} {' '.join(o)} {int(r.tag_range[0])} {int(r.tag_range[1])}")
        lines += ["", "Frame Atoms", "", "# tag rve" + (" Ax Ay Az" if self.area is not None else "")]
        for q, t in enumerate(self.tags):
            row = f"{int(t)} {int(self.rve[q]) + 1}"
            if self.area is not None:
                row += " " + " ".join(repr(float(c)) for c in self.area[q])
            lines.append(row)
        if len(self.links):
            lines += ["", "Links", "", "# tag_minus tag_plus"]
            lines += [f"{int(a)} {int(b)}" for a, b in self.links]
        if len(self.facets):
            lines += ["", "Facets", "", "# rve tags"]
            lines += [f"{int(k) + 1} " + " ".join(str(int(t)) for t in f)
                      for k, f in zip(self.facet_rve, self.facets)]
        with open(path, "w") as fh:
            fh.write("\n".join(lines) + "\n")

    @classmethod
    def read(cls, path):
        """Read a frame file (the layout only: the fixes validate the content).

        A file that cannot be read, is not text or breaks the layout
        (``doc/frame_file.md``) is refused with a :class:`SetupError` naming
        the file and the line: a count that is not an integer, a row with the
        wrong number of columns or a word that is not a number, a missing
        section, or a section whose entries differ from its header count.
        """
        where = f"frame file {path}"
        try:
            with open(path, "rb") as fh:
                data = fh.read()
        except OSError as err:
            raise SetupError(f"{where}: cannot read it ({err.strerror})") from None
        try:
            raw = data.decode("utf-8").splitlines()
        except UnicodeDecodeError:
            raise SetupError(f"{where}: not a text file (a frame file is text, doc/frame_file.md)") from None
        if not raw or not raw[0].startswith("rvelab frame"):
            raise SetupError(f"{path} line 1: not a frame file (must start with 'rvelab frame')")
        counts, sections, current = {}, {}, None
        for number, line in enumerate(raw[1:], start=2):
            words = line.split("#", 1)[0].split()
            if not words:
                continue
            text = " ".join(words)
            if text in _SECTIONS:
                if text in sections:
                    raise SetupError(f"{where} line {number}: section '{text}' given twice")
                current = sections.setdefault(text, [])
            elif current is None:
                key = " ".join(words[1:])
                if key not in _COUNTS:
                    raise SetupError(f"{where} line {number}: unknown header line {line.strip()!r}; "
                                     f"allowed: N {', N '.join(_COUNTS)}")
                counts[key] = (_integer(words[0], where, number), number)
            else:
                current.append((number, words))
        dim = counts.get("dimension", (3, 0))[0]
        if dim not in (2, 3):
            raise SetupError(f"{where} line {counts['dimension'][1]}: dimension must be 2 or 3, got {dim}")
        for name in ("RVEs", "Frame Atoms"):
            if name not in sections:
                raise SetupError(f"{where}: no '{name}' section (doc/frame_file.md)")
        for name, key in _SECTIONS.items():
            given = len(sections.get(name, []))
            if key in counts and counts[key][0] != given:
                raise SetupError(f"{where} line {counts[key][1]}: the header says {counts[key][0]} {key}, "
                                 f"section '{name}' has {given}")
        rv = [_row(w, n, where, "RVEs", (7,), "id volume ox oy oz tag_lo tag_hi", "iffffii")
              for n, w in sections["RVEs"]]
        rves = [RVEInfo(w[1], tuple(w[2:5]), (w[5], w[6])) for w in sorted(rv, key=lambda w: w[0])]
        atoms = [_row(w, n, where, "Frame Atoms", (2, 5), "tag rve [Ax Ay Az]", "iifff")
                 for n, w in sections["Frame Atoms"]]
        widths = {len(w) for w in atoms}
        if len(widths) > 1:
            n = next(n for (n, w), a in zip(sections["Frame Atoms"], atoms) if len(a) != len(atoms[0]))
            raise SetupError(f"{where} line {n}: every 'Frame Atoms' line gives its area vector or none does")
        area = np.array([w[2:5] for w in atoms]) if atoms and len(atoms[0]) == 5 else None
        links = [_row(w, n, where, "Links", (2,), "tag_minus tag_plus", "ii")
                 for n, w in sections.get("Links", [])]
        facets = [_row(w, n, where, "Facets", (1 + dim,), "rve tag tag" + (" tag" if dim == 3 else ""), "i" * 4)
                  for n, w in sections.get("Facets", [])]
        return cls(
            dimension=dim,
            rves=rves,
            tags=[w[0] for w in atoms],
            rve=[w[1] - 1 for w in atoms],
            area=area,
            links=[[w[0], w[1]] for w in links],
            facets=[w[1:] for w in facets],
            facet_rve=[w[0] - 1 for w in facets],
        )


#: the sections of a frame file and the header count of each
_SECTIONS = {"RVEs": "rves", "Frame Atoms": "frame atoms", "Links": "links", "Facets": "facets"}
_COUNTS = ("dimension", "rves", "frame atoms", "links", "facets")


def _integer(word, where, number):
    try:
        return int(word)
    except ValueError:
        raise SetupError(f"{where} line {number}: {word!r} is not an integer") from None


def _row(words, number, where, section, widths, columns, kinds):
    """One section line as numbers (``kinds``: i integer, f float per column), or a SetupError naming the line."""
    if len(words) not in widths:
        raise SetupError(f"{where} line {number}: a '{section}' line has the columns {columns}, "
                         f"got {len(words)} numbers")
    out = []
    for word, kind in zip(words, kinds):
        try:
            out.append(int(word) if kind == "i" else float(word))
        except ValueError:
            what = "an integer" if kind == "i" else "a number"
            raise SetupError(f"{where} line {number}: {word!r} in '{section}' is not {what} "
                             f"(columns {columns})") from None
    return out
