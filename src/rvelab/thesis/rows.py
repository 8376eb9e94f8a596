"""One row of a thesis example's table: quantity | thesis | rvelab | holds | note."""

from dataclasses import dataclass


@dataclass
class Row:
    """``holds``: True or False where the thesis states a relation, None where it reports a number."""

    quantity: str
    thesis: str
    rvelab: str
    holds: bool | None = None
    note: str = ""
    relation: str = ""  # the relation (function) that made the row
