"""Warnings that a person reads: a condition is said when it starts, again when it grows, and summed up at the end.

A run reports a condition (e.g. frame particles that lost all contacts) at
every load step it holds; :class:`Notices` turns that into a warning when it
first appears, another when its count has doubled since the last warning,
and one summary line per condition at the end of the run (how many steps,
first and worst step). The per-step numbers stay in the result file.
"""

import warnings
from dataclasses import dataclass


@dataclass
class _Condition:
    first: str  # where it was first seen
    worst: str
    worst_count: int
    warned_count: int
    steps: int = 1


class Notices:
    """Deduplicated warnings of one run."""

    def __init__(self):
        self._conditions = {}

    def report(self, key, count, where, message, category=UserWarning):
        """Condition ``key`` holds ``count`` times at ``where``; warn with ``message`` if it is new or has doubled."""
        if count <= 0:
            return
        c = self._conditions.get(key)
        if c is None:
            self._conditions[key] = _Condition(where, where, count, count)
            warnings.warn(message, category, stacklevel=3)
            return
        c.steps += 1
        if count > c.worst_count:
            c.worst, c.worst_count = where, count
        if count >= 2 * c.warned_count:
            before, c.warned_count = c.warned_count, count
            warnings.warn(f"{message} (up from {before} when last warned; every step's count is in the "
                          f"result file)", category, stacklevel=3)

    def summary(self):
        """One line per condition seen: steps, first, worst."""
        return [f"{key}: in {c.steps} load step(s), first at {c.first}, worst {c.worst_count} at {c.worst}"
                for key, c in self._conditions.items()]
