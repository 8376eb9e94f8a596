"""Compare two rvelab result files dataset by dataset and attribute by attribute, bytewise.

    python tools/compare_results.py BEFORE.h5 AFTER.h5

Left out: ``wall_time`` and ``rank_cpu_time`` (times), the version, platform
and time attributes, and whatever AFTER adds (new datasets or attributes are
listed, not counted as differences). Exits 1 if a dataset or attribute that
both files hold differs, or one that BEFORE holds is missing from AFTER.
"""

import sys

import h5py
import numpy as np

SKIP_DATASETS = ("wall_time", "rank_cpu_time")


def skipped_attribute(name):
    return name.endswith("_version") or name in ("platform", "created", "wall_time") or "time" in name


def items(h5):
    out = {}
    h5.visititems(lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) else None)
    return out


def attributes(h5):
    out = {("/", k): v for k, v in h5.attrs.items()}
    h5.visititems(lambda n, o: out.update({(n, k): v for k, v in o.attrs.items()}))
    return out


def same(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def compare(before, after):
    differ, added = [], []
    with h5py.File(before, "r") as f, h5py.File(after, "r") as g:
        for what, old, new, skip in (("dataset", items(f), items(g), lambda n: n.split("/")[-1] in SKIP_DATASETS),
                                     ("attribute", attributes(f), attributes(g), lambda k: skipped_attribute(k[1]))):
            for name, value in old.items():
                if skip(name):
                    continue
                if name not in new:
                    differ.append(f"{what} {name}: missing")
                elif not same(value, new[name]):
                    differ.append(f"{what} {name}: differs")
            added += [f"{what} {n}" for n in new if n not in old]
    return differ, added


if __name__ == "__main__":
    differ, added = compare(sys.argv[1], sys.argv[2])
    for line in differ:
        print("DIFFERS", line)
    for line in added:
        print("added", line)
    print(f"{sys.argv[2]}: {'equal' if not differ else f'{len(differ)} differences'}")
    sys.exit(1 if differ else 0)
