"""Validation tables: one row per compared quantity, printed and written as CSV."""

import csv
import math
from dataclasses import dataclass, field


@dataclass
class Row:
    """One compared quantity.

    ``error`` is the relative error (or, for rows that are not a comparison, the
    number the tolerance applies to, e.g. the departure of an observed order from
    its expected value); the row passes when ``passed`` holds.
    """

    quantity: str
    value: float
    reference: float
    error: float
    tolerance: float
    passed: bool
    unit: str = ""
    note: str = ""

    @classmethod
    def compare(cls, quantity, value, reference, tolerance, unit="", note="", scale=None):
        """Relative error |value - reference| / |scale or reference| against ``tolerance``."""
        scale = abs(reference) if scale is None else abs(scale)
        err = abs(value - reference) / scale if scale > 0 else abs(value - reference)
        ok = bool(math.isfinite(err) and err <= tolerance)
        return cls(quantity, float(value), float(reference), float(err), float(tolerance), ok, unit, note)

    @classmethod
    def normwise(cls, quantity, value, reference, tolerance, unit="", note=""):
        """Arrays: largest component difference over the largest reference component.

        The row shows the largest component of each array.
        """
        import numpy as np

        value, reference = np.asarray(value, dtype=float), np.asarray(reference, dtype=float)
        scale = np.abs(reference).max()
        err = float(np.abs(value - reference).max() / scale) if scale > 0 else float(np.abs(value).max())
        ok = bool(math.isfinite(err) and err <= tolerance)
        return cls(quantity, float(np.abs(value).max()), float(scale), err, float(tolerance), ok, unit, note)

    @classmethod
    def at_least(cls, quantity, value, bound, tolerance=0.0, unit="", note=""):
        """A bound: passes when value >= bound - tolerance (no relative error is shown)."""
        ok = bool(math.isfinite(value) and bound - value <= tolerance)
        return cls(quantity, float(value), float(bound), float("nan"), float(tolerance), ok, unit,
                   note or f"bound: value >= {bound:g} - tolerance")

    @classmethod
    def info(cls, quantity, value, reference=float("nan"), unit="", note=""):
        """A measured number without a pass criterion (always passes, shown as 'info')."""
        finite = math.isfinite(reference) and reference != 0
        err = abs(value - reference) / abs(reference) if finite else float("nan")
        return cls(quantity, float(value), float(reference), err, float("nan"), True, unit, note or "info")


@dataclass
class Table:
    """A titled list of rows (one table of ``rvelab validate``)."""

    name: str
    title: str
    rows: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    wall: float = 0.0

    @property
    def passed(self):
        return all(r.passed for r in self.rows)

    def add(self, row):
        self.rows.append(row)
        return row

    def format(self):
        """Plain-text table (quantity, rvelab, reference, relative error, tolerance, pass)."""
        head = ("quantity", "rvelab", "reference", "rel. error", "tolerance", "pass")
        cells = [head]
        for r in self.rows:
            status = "info" if math.isnan(r.tolerance) else ("yes" if r.passed else "NO")
            q = f"{r.quantity} [{r.unit}]" if r.unit else r.quantity
            cells.append((q, _num(r.value), _num(r.reference), _num(r.error, 2), _num(r.tolerance, 2), status))
        widths = [max(len(c[i]) for c in cells) for i in range(len(head))]
        lines = [f"== {self.title} ({self.wall:.1f} s)"]
        for k, c in enumerate(cells):
            lines.append("  ".join(s.ljust(w) if i == 0 else s.rjust(w) for i, (s, w) in enumerate(zip(c, widths))))
            if k == 0:
                lines.append("  ".join("-" * w for w in widths))
        lines += [f"   {n}" for n in self.notes]
        return "\n".join(lines)

    def markdown(self):
        """The table as GitHub markdown (for benchmarks/README.md and doc/validation.md)."""
        out = [f"**{self.title}** ({self.wall:.0f} s)", "",
               "| quantity | rvelab | reference | rel. error | tolerance | pass |", "|---|---|---|---|---|---|"]
        for r in self.rows:
            status = "info" if math.isnan(r.tolerance) else ("yes" if r.passed else "**no**")
            q = (f"{r.quantity} [{r.unit}]" if r.unit else r.quantity).replace("|", "\\|")
            out.append(f"| {q} | {_num(r.value)} | {_num(r.reference)} | {_num(r.error, 2)} | "
                       f"{_num(r.tolerance, 2)} | {status} |")
        if self.notes:
            out += ["", "```text"] + list(self.notes) + ["```"]
        return "\n".join(out)

    def write_csv(self, path):
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["quantity", "unit", "rvelab", "reference", "rel_error", "tolerance", "pass", "note"])
            for r in self.rows:
                w.writerow([r.quantity, r.unit, repr(r.value), repr(r.reference), repr(r.error),
                            repr(r.tolerance), r.passed, r.note])


def _num(v, digits=6):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if v == 0:
        return "0"
    return f"{v:.{digits}g}"
