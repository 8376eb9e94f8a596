"""The value rules of scene keys: what each key of a scene may hold, and the message if it does not.

:class:`Rule` and the rules of each kind of value (:func:`count`,
:func:`number`, :func:`choice`, :func:`numbers`, :func:`strings`,
:func:`flag`, :func:`text`, :func:`filename`): the ranges of :data:`rvelab.scene.RULES` and
:data:`rvelab.fe2.scene.FE2_RULES`; :func:`check_value` applies one. Checked
without LAMMPS, without building an RVE and without the optional extras; the
checks that need a scene's files or an estimate are :func:`rvelab.check.preflight`.
"""

import math
from dataclasses import dataclass
from typing import Callable


@dataclass(frozen=True)
class Rule:
    """What a scene key may hold: ``ok(value)`` decides, ``allowed`` says it in words.

    ``why`` (optional) explains the key and is put after its name in the message.
    """

    ok: Callable
    allowed: str
    why: str = ""
    names_file: bool = False  # the value is a file the scene reads (resolved against the scene's folder)

    def message(self, section, key, value):
        """``[section] key (why) must be <allowed>, got <value>``."""
        why = f" ({self.why})" if self.why else ""
        return f"[{section}] {key}{why} must be {self.allowed}, got {show(value)}"


def show(value):
    """A value as a message shows it: strings quoted, large numbers as 1e+10, others as written."""
    if isinstance(value, float) and math.isfinite(value) and abs(value) >= 1e6:
        return f"{value:.6g}"
    return repr(value) if isinstance(value, str) else str(value)


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def count(minimum=1, why=""):
    """An integer >= ``minimum``."""
    return Rule(lambda v: v >= minimum, f"an integer >= {minimum}", why)


def _interval(gt, ge, lt, le):
    lo = f"({gt:g}" if gt is not None else (f"[{ge:g}" if ge is not None else None)
    hi = f"{lt:g})" if lt is not None else (f"{le:g}]" if le is not None else None)
    if lo and hi:
        return f"in {lo}, {hi}"
    if lo:
        return f"{'>' if gt is not None else '>='} {lo[1:]}"
    if hi:
        return f"{'<' if lt is not None else '<='} {hi[:-1]}"
    return "a finite number"


def _within(v, gt, ge, lt, le):
    return ((gt is None or v > gt) and (ge is None or v >= ge) and (lt is None or v < lt)
            and (le is None or v <= le))


def number(gt=None, ge=None, lt=None, le=None, why=""):
    """A finite number within the given bounds (``gt`` > , ``ge`` >=, ``lt`` <, ``le`` <=)."""
    return Rule(lambda v: _within(v, gt, ge, lt, le), _interval(gt, ge, lt, le), why)


def choice(*names, why=""):
    """One of ``names``."""
    text = " or ".join(map(str, names)) if len(names) <= 2 else f"one of {', '.join(map(str, names))}"
    return Rule(lambda v: v in names, text, why)


def numbers(lengths, gt=None, ge=None, lt=None, le=None, allowed=None, why=""):
    """A list of ``lengths`` (a tuple of allowed lengths) finite numbers within the given bounds."""
    def ok(v):
        return len(v) in lengths and all(_is_number(x) and _within(x, gt, ge, lt, le) for x in v)

    n = " or ".join(map(str, lengths))
    return Rule(ok, allowed or f"a list of {n} numbers {_interval(gt, ge, lt, le)}", why)


def strings(minimum=1, why=""):
    """A list of at least ``minimum`` non-empty strings."""
    return Rule(lambda v: len(v) >= minimum and all(isinstance(x, str) and x for x in v),
                f"a list of at least {minimum} non-empty strings", why)


def flag(why=""):
    """true or false (a TOML boolean, not 0, 1 or "yes")."""
    return Rule(lambda v: isinstance(v, bool), "true or false", why)


def text(why=""):
    """Any string."""
    return Rule(lambda v: True, "a string", why)


def filename(why=""):
    """A file name (checked for existence before the run)."""
    return Rule(lambda v: bool(v.strip()), "a file name", why, names_file=True)


def check_value(rule, section, key, value, fail):
    """Apply ``rule`` to a given value; ``fail(message)`` raises."""
    if not rule.ok(value):
        fail(rule.message(section, key, value))
