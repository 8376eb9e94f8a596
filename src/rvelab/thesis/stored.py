"""What ``rvelab thesis report`` keeps of a run once its result files are gone.

The full runs take hours and their result files (restarts, configurations,
dumps) are not committed, so a report rebuilt on another machine would lose
every example not run there again. The report therefore keeps, in a store
directory that is committed (default ``benchmarks/summaries/thesis``):

* ``<example>.md``: the example's section as last rendered from its result
  files (table, run line, figure links; the figures are in ``doc/figures``);
* ``<stem>.h5``: a digest of each complete result file (or partial FE² one), its load-step arrays
  (F, σ̄, coordination, relaxation steps, wall time, ...) and scene, without the
  relaxation histories, configurations, stored RVE states, checkpoints and
  dumps: tens of kilobytes, enough for the relations between examples;
* ``between.json``: the rows of every relation between examples, by relation
  and example names, for those whose inputs are neither on disk nor digested.

An example with complete result files is always rendered from them and its
stored section and digests are replaced.
"""

import json
from dataclasses import asdict
from pathlib import Path

from rvelab.thesis.rows import Row

DEFAULT_STORE = Path("benchmarks") / "summaries" / "thesis"
_SKIP = ("relaxation", "configuration", "rve_positions", "checkpoint",  # histories, particle states, restarts
         "frame_contacts")  # contacts of every frame particle at every step (their counts are kept)


class Store:
    """The committed summaries of the thesis runs in ``directory``."""

    def __init__(self, directory):
        self.dir = Path(directory)

    # -- sections ------------------------------------------------------------------
    def section(self, name):
        """The stored Markdown lines of example ``name``'s section, or None."""
        f = self.dir / f"{name}.md"
        return f.read_text().splitlines() if f.exists() else None

    def save_section(self, name, lines):
        self.dir.mkdir(parents=True, exist_ok=True)
        (self.dir / f"{name}.md").write_text("\n".join(lines).rstrip() + "\n")

    # -- digests -------------------------------------------------------------------
    def write_digest(self, result):
        """A digest of ``result`` (a :class:`rvelab.thesis.relations.Result` of a complete run) as
        ``<its stem>.h5`` in the store; returns its path."""
        return write_digest(result.path, self.dir / result.path.name, summary=json.dumps(result.summary))

    # -- relations between examples ----------------------------------------------------
    def between(self):
        """{key: [Row]} of the stored relations between examples."""
        f = self.dir / "between.json"
        if not f.exists():
            return {}
        return {k: [Row(**r) for r in rows] for k, rows in json.loads(f.read_text()).items()}

    def save_between(self, rows_by_key):
        self.dir.mkdir(parents=True, exist_ok=True)
        data = {k: [asdict(r) for r in rows] for k, rows in rows_by_key.items()}
        (self.dir / "between.json").write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n")


def write_digest(path, out, **attrs):
    """A copy of the result file ``path`` as ``out`` without its raw data (:data:`_SKIP`), with
    ``attrs`` and ``digest_of`` (the file's name) added to its attributes; written whole or not at
    all. Returns ``out``."""
    import h5py

    path, out = Path(path), Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".h5.new")
    with h5py.File(path, "r") as src, h5py.File(tmp, "w") as dst:
        _copy(src, dst)
        dst.attrs["digest_of"] = path.name
        for k, v in attrs.items():
            dst.attrs[k] = v
    tmp.replace(out)
    return out


def _copy(src, dst):
    """Attributes, datasets and groups of ``src`` into ``dst``, without the raw data (:data:`_SKIP`)."""
    import h5py

    for k, v in src.attrs.items():
        dst.attrs[k] = v
    for k, item in src.items():
        if k in _SKIP:
            continue
        if isinstance(item, h5py.Group):
            _copy(item, dst.create_group(k))
        else:
            data = item[()]
            dst.create_dataset(k, data=data, **({"compression": "gzip"} if getattr(data, "size", 1) > 16 else {}))


def between_key(relation, *names):
    """The key of a relation between examples: ``relation: name, name | name, ...``."""
    return f"{relation}: " + " | ".join(", ".join(n) if isinstance(n, (tuple, list)) else n for n in names)
