"""Write doc/api.md, the reference of rvelab's public Python names, from their docstrings.

    .venv/bin/python tools/api_doc.py            # rewrite doc/api.md
    .venv/bin/python tools/api_doc.py --check    # exit 1 if doc/api.md is not current

Public: every module of the package whose name has no part starting with
``_``, and in it every class and function defined there (not imported) whose
name does not start with ``_``, with its signature and the first paragraph of
its docstring; classes also list their public methods and properties.
"""

import argparse
import importlib
import inspect
import pkgutil
import sys
from pathlib import Path

import rvelab

OUT = Path(__file__).resolve().parents[1] / "doc" / "api.md"


def first_paragraph(obj):
    doc = inspect.getdoc(obj) or ""
    return " ".join(doc.split("\n\n")[0].split())


def signature(obj):
    try:
        return str(inspect.signature(obj))
    except (TypeError, ValueError):
        return "(...)"


def public_modules():
    names = ["rvelab"]
    for info in pkgutil.walk_packages(rvelab.__path__, "rvelab."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return sorted(names)


def members(module):
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        if inspect.isclass(obj) or inspect.isfunction(obj):
            yield name, obj


def class_members(cls):
    for name, obj in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(obj, property):
            yield name, "", first_paragraph(obj)
        elif inspect.isfunction(obj) or isinstance(obj, (classmethod, staticmethod)):
            fn = obj.__func__ if isinstance(obj, (classmethod, staticmethod)) else obj
            yield name, signature(fn), first_paragraph(fn)


def render():
    lines = ["# API reference", "",
             "The public Python names of rvelab, from their docstrings (written by `tools/api_doc.py`; "
             "a test checks it is current). `doc/architecture.md` says how the modules fit together.", ""]
    for name in public_modules():
        module = importlib.import_module(name)
        lines += [f"## `{name}`", "", first_paragraph(module), ""]
        if name == "rvelab":
            lines += ["Re-exports: " + ", ".join(f"`{n}`" for n in rvelab.__all__ if n != "__version__"), ""]
            continue
        for member, obj in members(module):
            kind = "class" if inspect.isclass(obj) else "def"
            lines += [f"* `{kind} {member}{signature(obj)}` — {first_paragraph(obj)}"]
            if inspect.isclass(obj):
                for m, sig, doc in class_members(obj):
                    lines += [f"  * `{m}{sig}`" + (f" — {doc}" if doc else "")]
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if doc/api.md differs")
    args = parser.parse_args(argv)
    text = render()
    if args.check:
        current = OUT.read_text() if OUT.exists() else ""
        if current != text:
            print(f"{OUT} is not current: run python tools/api_doc.py", file=sys.stderr)
            return 1
        return 0
    OUT.write_text(text)
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
