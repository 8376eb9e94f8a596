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
        """Read a frame file (no validation beyond the layout: the fixes validate)."""
        with open(path) as fh:
            raw = fh.read().splitlines()
        if not raw or not raw[0].startswith("rvelab frame"):
            raise SetupError(f"{path} line 1: not a frame file (must start with 'rvelab frame')")
        counts, sections, current = {}, {}, None
        for line in raw[1:]:
            words = line.split("#", 1)[0].split()
            if not words:
                continue
            text = " ".join(words)
            if text in ("RVEs", "Frame Atoms", "Links", "Facets"):
                current = sections.setdefault(text, [])
            elif current is None:
                counts[" ".join(words[1:])] = int(words[0])
            else:
                current.append(words)
        dim = counts.get("dimension", 3)
        rves = [RVEInfo(float(w[1]), tuple(float(c) for c in w[2:5]), (int(w[5]), int(w[6])))
                for w in sorted(sections["RVEs"], key=lambda w: int(w[0]))]
        atoms = sections["Frame Atoms"]
        area = None
        if atoms and len(atoms[0]) == 5:
            area = np.array([[float(c) for c in w[2:5]] for w in atoms])
        facets = sections.get("Facets", [])
        return cls(
            dimension=dim,
            rves=rves,
            tags=[int(w[0]) for w in atoms],
            rve=[int(w[1]) - 1 for w in atoms],
            area=area,
            links=[[int(w[0]), int(w[1])] for w in sections.get("Links", [])],
            facets=[[int(t) for t in w[1:]] for w in facets],
            facet_rve=[int(w[0]) - 1 for w in facets],
        )
