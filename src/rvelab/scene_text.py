"""Variants of a scene file as text: keys set in their sections, every other line (and comment) kept.

The thesis's seed and equilibrium variants, the benchmarks' shortened paths
and other schemes are all the packaged scene with a few values changed; a
variant written as text stays a scene a user can read, run and resume.
"""

import json
import re

from rvelab.errors import SetupError

_SECTION = re.compile(r"^\s*\[([^\[\]]+)\]\s*(#.*)?$")


def toml_value(value):
    """``value`` (bool, int, float, str or a list of them) as TOML."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise SetupError(f"scene text: cannot write {value!r} ({type(value).__name__}) as a TOML value")


def set_keys(text, values, where="<scene>"):
    """``text`` with ``values`` {"section.key": value} set: the key's line in its section replaced
    (its comment dropped; values on one line, as the packaged scenes write them), or the key added as
    the section's first line; a section the text does not have is added at its end."""
    lines = text.splitlines()
    missing = sorted({d.rpartition(".")[0] for d in values} - {m.group(1).strip() for m in map(_SECTION.match, lines) if m})
    for section in missing:
        lines += ["", f"[{section}]"]
    heads = {}
    for i, line in enumerate(lines):
        m = _SECTION.match(line)
        if m:
            heads[m.group(1).strip()] = i
    order = sorted(heads.items(), key=lambda kv: kv[1])
    added = {}
    for dotted, value in values.items():
        section, _, key = dotted.rpartition(".")
        if not section or not key:
            raise SetupError(f"{where}: a scene value is set as 'section.key', got {dotted!r}")
        start = heads[section] + 1
        later = [i for _, i in order if i > heads[section]]
        end = later[0] if later else len(lines)
        pattern = re.compile(rf"^\s*{re.escape(key)}\s*=")
        hits = [i for i in range(start, end) if pattern.match(lines[i])]
        if hits:
            lines[hits[0]] = f"{key} = {toml_value(value)}"
        else:
            added.setdefault(heads[section], []).append(f"{key} = {toml_value(value)}")
    for head in sorted(added, reverse=True):  # from the end, so earlier indices stay
        lines[head + 1:head + 1] = added[head]
    return "\n".join(lines) + ("\n" if text.endswith("\n") else "")
