"""A seeded fuzzer over the packaged scenes: every mutation is refused with one message or accepted.

Each case takes a shipped scene (``inputs/scenes``, the packaged defaults, the thesis's quick variants)
and changes it one way: a value out of range or of the wrong type (``scene_text.set_keys``), an unknown
or a missing key, an unknown section, another encoding, a byte-order mark, a truncated file. Then
``rvelab check`` must exit 2 with ``rvelab: scene <file>: ...`` naming a ``[section] key`` or a file, or
accept the scene (exit 0); never a traceback, never longer than :data:`BOUND` seconds. A refused case
is also run (``rvelab run --out``): the same exit, nothing written. The seed is fixed; ``-m slow`` tries
:data:`LONG` cases instead of :data:`SHORT`.
"""

import random
import re
import shutil
import signal
import time
import tomllib
from pathlib import Path

import pytest

from rvelab.cli import main
from rvelab.scene_text import set_keys

ROOT = Path(__file__).resolve().parents[1]
BASES = sorted((ROOT / "inputs" / "scenes").glob("*.toml")) + sorted((ROOT / "src" / "rvelab" / "scenes").glob("*.toml")) \
    + sorted((ROOT / "inputs" / "scenes" / "thesis").glob("*quick*.toml"))
SIBLINGS = sorted((ROOT / "inputs" / "scenes").glob("*.F"))  # the load tables the scenes name
SHORT, LONG, SEED = 2000, 30000, 20261225
BOUND = 20.0  # seconds a check may take
ODD_VALUES = [-1, 0, -1e308, 1e308, 1e-300, float("nan"), float("inf"), -0.0, 2**63 - 1, 10**30, "x", "",
              [], [1, 2, 3], True, 0.5, 3, -2.5]


def mutations(text, rng):
    """One mutation of the scene ``text``: (description, bytes)."""
    raw = tomllib.loads(text)
    keys = [(s, k) for s, section in raw.items() if isinstance(section, dict) for k in section]
    kind = rng.randrange(9)
    if kind <= 2:  # a value out of range or of another type
        s, k = rng.choice(keys)
        v = rng.choice(ODD_VALUES)
        return f"[{s}] {k} = {v!r}", set_keys(text, {f"{s}.{k}": v}).encode()
    if kind == 3:  # an unknown key
        s = rng.choice(sorted(raw))
        return f"[{s}] unknown key", set_keys(text, {f"{s}.no_such_key": 1}).encode()
    if kind == 4:  # a key removed
        s, k = rng.choice(keys)
        lines = text.splitlines()
        section, out = None, []
        for line in lines:
            m = re.match(r"^\s*\[([^\[\]]+)\]", line)
            section = m.group(1).strip() if m else section
            if not (section == s and re.match(rf"^\s*{re.escape(k)}\s*=", line)):
                out.append(line)
        return f"[{s}] {k} removed", ("\n".join(out) + "\n").encode()
    if kind == 5:  # an unknown section
        return "unknown section", (text + "\n[no_such_section]\nx = 1\n").encode()
    if kind == 6:  # another encoding
        enc = rng.choice(["latin-1", "utf-16", "cp1252"])
        return f"encoded {enc}", ("# \u00e9t\u00e9\n" + text).encode(enc, errors="replace")
    if kind == 7:  # a byte-order mark, or a key outside any section
        if rng.random() < 0.5:
            return "byte-order mark", b"\xef\xbb\xbf" + text.encode()
        return "key outside any section", ("stray = 1\n" + text).encode()
    data = text.encode()  # truncated at a random byte
    cut = rng.randrange(len(data))
    return f"truncated at byte {cut}", data[:cut]


class TooLong(Exception):
    pass


def check_case(tmp_path, capsys, base, desc, data):
    """``rvelab check`` on the mutated scene: exit 0, or exit 2 with one message naming a key or file."""
    folder = tmp_path / base.stem
    folder.mkdir(exist_ok=True)
    for f in SIBLINGS:
        shutil.copy(f, folder / f.name)
    path = folder / "scene.toml"
    path.write_bytes(data)

    def too_long(signum, frame):
        raise TooLong()

    old = signal.signal(signal.SIGALRM, too_long)
    signal.setitimer(signal.ITIMER_REAL, BOUND)
    t0 = time.perf_counter()
    try:
        code = main(["check", str(path)])
    except TooLong:
        pytest.fail(f"{base.name}, {desc}: rvelab check took more than {BOUND} s")
    except BaseException as err:  # noqa: BLE001 - anything that escapes main is a traceback for the user
        pytest.fail(f"{base.name}, {desc}: {type(err).__name__}: {err}")
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    err = capsys.readouterr().err
    assert code in (0, 2), f"{base.name}, {desc}: exit {code}: {err}"
    if code == 2:
        assert err.startswith(f"rvelab: scene {path}: ") and err.count("\n") == 1, f"{base.name}, {desc}: {err}"
        assert re.search(r"\[[a-z_]+\]|\[scene\]|kind|file|UTF-8|TOML|empty|section", err), f"{base.name}, {desc}: {err}"
    return code, path, time.perf_counter() - t0


def fuzz(tmp_path, capsys, n):
    rng = random.Random(SEED)
    refused = accepted = 0
    for i in range(n):
        base = rng.choice(BASES)
        desc, data = mutations(base.read_text(), rng)
        code, path, _ = check_case(tmp_path, capsys, base, desc, data)
        if code == 0:
            accepted += 1
            continue
        refused += 1
        if i % 4 == 0:  # a run refuses it alike, before anything is written
            out = path.parent / "out" / "r.h5"
            assert main(["run", str(path), "--out", str(out), "--no-plot"]) == 2, f"{base.name}, {desc}"
            capsys.readouterr()
            assert not out.parent.exists(), f"{base.name}, {desc}: run wrote {out.parent}"
    return refused, accepted


def test_fuzzed_scenes_are_refused_with_one_message_or_accepted(tmp_path, capsys):
    refused, accepted = fuzz(tmp_path, capsys, SHORT)
    assert refused > SHORT // 2  # most mutations are refused: the fuzzer reaches the checks


@pytest.mark.slow
def test_fuzzed_scenes_long(tmp_path, capsys):
    refused, accepted = fuzz(tmp_path, capsys, LONG)
    print(f"fuzzer: {LONG} cases, {refused} refused, {accepted} accepted")
