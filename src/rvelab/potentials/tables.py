"""Setfl tables of the analytic forms for scenes: written once per form, parameters and cutoff.

A scene asks for ``[potential] style = "eam/alloy"`` with ``analytic =
"sutton-chen"`` (or ``"huang-eam"``), ``parameters = "Cu"`` (a Table 3 metal,
or ``"Al-2d"``/``"Al-3d"``) and optionally ``cutoff`` (Å, default the form's).
The table goes to ``$RVELAB_POTENTIALS`` or, without it, the user cache
(``$XDG_CACHE_HOME/rvelab/potentials``, default ``~/.cache``). Its name carries
a hash of everything that determines its content, so a table is never reused
for other parameters, and concurrent runs write it atomically.
"""

import hashlib
import os
from pathlib import Path

from rvelab.potentials import setfl
from rvelab.potentials.forms import analytic_form


def tables_dir():
    """Directory of the generated tables (created if missing)."""
    root = os.environ.get("RVELAB_POTENTIALS")
    if not root:
        cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        root = os.path.join(cache, "rvelab", "potentials")
    path = Path(root)
    path.mkdir(parents=True, exist_ok=True)
    return path


def analytic_table(name, parameters, cutoff=None, where="potential"):
    """Path of the setfl table of analytic form ``name`` with ``parameters``, written if absent.

    Returns (path, form). ``cutoff`` in Å (None or 0: the form's default).
    """
    form = analytic_form(name, parameters, where)
    cutoff = float(cutoff) if cutoff else form.default_cutoff()
    key = repr((form, cutoff, setfl.NR, setfl.NRHO, setfl.BEYOND, setfl.CORE, setfl.DENSITY_HEADROOM))
    digest = hashlib.sha1(key.encode()).hexdigest()[:10]
    stem = setfl.table_name(form, cutoff).removesuffix(".eam.alloy")
    path = tables_dir() / f"{stem}_{digest}.eam.alloy"
    if not path.is_file():
        setfl.write_setfl(form, path, cutoff)
    return path, form
