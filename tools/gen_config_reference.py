"""Write docs/reference/config.md: every configuration key with its type, default and range.

The page is generated, never edited by hand, so it cannot drift from the code:

* keys, types and defaults come from walking the fields of one root dataclass (``ROOT``)
  and every dataclass nested in it (``Dict[str, X]`` fields become ``name.<key>.field``);
* each field's description is the docstring written under it in its class;
* the allowed range is what the class's own validation (``__post_init__``) says to a user
  who sets that one field to an out-of-range value, every other field at its default. A
  schema derived from a library dataclass (``Schema of pkg.mod.Class`` in its docstring) is
  documented and probed through that library class.

``tests/test_docs_reference.py`` regenerates the page and fails when the committed copy differs.

    python tools/gen_config_reference.py            # rewrite docs/reference/config.md
    python tools/gen_config_reference.py --check    # exit 1 if it is out of date
"""
from __future__ import annotations

import argparse
import ast
import dataclasses
import importlib
import inspect
import re
import sys
import textwrap
import types
import typing
from pathlib import Path

from afrlift.validation import InvalidValue

REPO = Path(__file__).resolve().parents[1]
OUTPUT = REPO / "docs" / "reference" / "config.md"


def root_config() -> type:
    """The root of the configuration tree (the one line to change if the schema moves)."""
    from orchestrator.schema import Config
    return Config


# --- where a field's documentation and validation live -------------------------------------

_DERIVED = re.compile(r"Schema of ([\w.]+)\.(\w+)")


def library_class(cls: type) -> type:
    """The class whose docstrings and validation describe ``cls``: itself, or the library
    dataclass a schema was derived from."""
    m = _DERIVED.match(cls.__doc__ or "")
    if m:
        try:
            return getattr(importlib.import_module(m.group(1)), m.group(2))
        except (ImportError, AttributeError):
            pass
    return cls


def _clean(text: str) -> str:
    """One line of Markdown from a docstring (reST's double backticks become single ones)."""
    return " ".join(text.split()).replace("``", "`")


def docstring_entries(cls: type) -> tuple[str, dict[str, str]]:
    """Split a class docstring that documents its fields as ``name: text`` (or
    ``a, b: text``) entries into its lead paragraph and one text per field."""
    doc = inspect.cleandoc(cls.__doc__ or "")
    if not dataclasses.is_dataclass(cls) or doc.startswith(cls.__name__ + "("):
        return "", {}
    names = sorted((f.name for f in dataclasses.fields(cls)), key=len, reverse=True)
    one = "|".join(re.escape(n) for n in names)
    entry = re.compile(rf"(?:^|(?<=\n)|(?<=; ))((?:{one})(?:, (?:{one}))*): ", re.M)
    matches = list(entry.finditer(doc))
    lead = doc[:matches[0].start()] if matches else doc
    texts: dict[str, str] = {}
    for m, nxt in zip(matches, matches[1:] + [None]):
        body = doc[m.end():nxt.start() if nxt else len(doc)].strip().rstrip(";")
        text = _clean(body)
        for name in m.group(1).split(", "):
            texts[name] = text[:1].upper() + text[1:]
    return _clean(lead.split("\n\n")[0]), texts


def field_docs(cls: type) -> dict[str, str]:
    """Per-field documentation of ``cls`` and its bases: the string literal right under a
    field, or else the field's entry in the class docstring."""
    docs: dict[str, str] = dict(docstring_entries(cls)[1])
    for klass in reversed(cls.__mro__):
        try:
            source = textwrap.dedent(inspect.getsource(klass))
        except (OSError, TypeError):
            continue
        body = ast.parse(source).body
        if not body or not isinstance(body[0], ast.ClassDef):
            continue
        stmts = body[0].body
        for stmt, nxt in zip(stmts, stmts[1:]):
            if (isinstance(stmt, ast.AnnAssign) and isinstance(stmt.target, ast.Name)
                    and isinstance(nxt, ast.Expr) and isinstance(nxt.value, ast.Constant)
                    and isinstance(nxt.value.value, str)):
                docs[stmt.target.id] = _clean(inspect.cleandoc(nxt.value.value))
    return docs


# --- types and defaults --------------------------------------------------------------------

def type_name(t) -> str:
    origin = typing.get_origin(t)
    args = typing.get_args(t)
    if origin in (typing.Union, types.UnionType):
        inner = [a for a in args if a is not type(None)]
        name = " | ".join(type_name(a) for a in inner)
        return f"{name} | None" if len(inner) < len(args) else name
    if origin in (list, tuple):
        elems = [a for a in args if a is not Ellipsis]
        return f"list[{type_name(elems[0]) if elems else 'any'}]"
    if origin is dict:
        return f"dict[{', '.join(type_name(a) for a in args)}]" if args else "dict"
    if t is typing.Any:
        return "any"
    return getattr(t, "__name__", str(t))


def default_of(f: dataclasses.Field):
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return dataclasses.MISSING


_NUMBER = re.compile(r"(?<![\w.])-?\d+\.\d+(?:e[-+]?\d+)?(?![\w.])|(?<![\w.])-?\d{13,}(?![\w.])")


def _short(match: re.Match) -> str:
    text = match.group(0)
    return f"{float(text):.6g}" if len(text) > 8 else text


def short_numbers(text: str) -> str:
    """Long float literals at six significant digits (1000000000000.0 -> 1e+12)."""
    return _NUMBER.sub(_short, text)


def show(value) -> str:
    if value is dataclasses.MISSING:
        return "(required)"
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(show(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {show(v)}" for k, v in value.items()) + "}"
    if isinstance(value, str):
        return repr(value) if value else "''"
    return short_numbers(repr(value))


# --- allowed ranges, from the validation itself ---------------------------------------------

_PROBES = {
    float: (1e300, -1e300),
    int: (10 ** 12, -(10 ** 12)),
    str: ("\x00",),
    bool: ("\x00",),
}


def _probes(t) -> tuple:
    origin = typing.get_origin(t)
    if origin in (typing.Union, types.UnionType):
        inner = [a for a in typing.get_args(t) if a is not type(None)]
        return _probes(inner[0]) if len(inner) == 1 else ()
    if origin in (list, tuple):
        return ((),)
    return _PROBES.get(t, ())


_PREFIXES = ("is outside the allowed range ", "must be an integer in ", "must be a number in ",
             "must be an integer in ", "must satisfy ", "must be ", "; allowed: ", "allowed: ")


def allowed_range(cls: type, name: str, hint) -> str:
    """What ``cls``'s validation allows for field ``name``, in its own words ('' if it checks
    nothing about it). Each probe sets that field alone to a value out of any sane range."""
    if not hasattr(cls, "__post_init__"):
        return ""
    for probe in _probes(hint):
        try:
            cls(**{name: probe})
        except InvalidValue as err:            # the validation helper keeps the parts apart
            if err.key != name:
                continue                      # another field's check fired first
            return _short_allowed(" ".join(err.allowed.split()))
        except (ValueError, TypeError) as err:
            text = " ".join(str(err).split())
            owner = rf"(?<![\w.])(?:\w+\.)?{re.escape(name)}\b"
            m = re.search(owner, text)
            if not m:
                continue                      # another field's check fired first
            rest = text[m.end():]
            rest = re.sub(r"^\s*=\s*" + re.escape(repr(probe)), "", rest)
            rest = re.sub(r",? got .*$", "", rest).strip(" ,;")
            rest = re.sub(r"^\w+ = \S+ ", "", rest)    # a second key the message names
            for prefix in _PREFIXES:
                if rest.startswith(prefix):
                    rest = rest[len(prefix):]
                    break
            return _short_allowed(rest)
        except Exception:                     # noqa: BLE001 - a probe that breaks elsewhere
            continue
    return ""


def _short_allowed(text: str) -> str:
    """The allowed values as the table shows them: the range alone for a number."""
    text = re.sub(r"^(?:a number|an integer|integer) in ", "", text.strip())
    return short_numbers(text.replace("one of (True, False)", "true or false").strip())


# --- the walk --------------------------------------------------------------------------------

@dataclasses.dataclass
class Row:
    key: str
    type: str
    default: str
    allowed: str
    doc: str


def walk(cls: type, prefix: str = "") -> tuple[list[Row], list[tuple[str, type]]]:
    """Rows of ``cls``'s scalar fields, and the nested sections (key, class) in field order."""
    lib = library_class(cls)
    docs = {**field_docs(cls), **field_docs(lib)} if lib is not cls else field_docs(cls)
    hints = typing.get_type_hints(cls)
    lib_hints = typing.get_type_hints(lib) if lib is not cls else hints
    lib_fields = {f.name for f in dataclasses.fields(lib)} if dataclasses.is_dataclass(lib) else set()
    rows, sections = [], []
    for f in dataclasses.fields(cls):
        t = hints[f.name]
        key = prefix + f.name
        if dataclasses.is_dataclass(t):
            sections.append((key, t))
            continue
        if typing.get_origin(t) is dict:
            args = typing.get_args(t)
            if len(args) == 2 and dataclasses.is_dataclass(args[1]):
                sections.append((key + ".<name>", args[1]))
                continue
        allowed = allowed_range(lib, f.name, lib_hints.get(f.name, t)) if f.name in lib_fields else ""
        rows.append(Row(key, type_name(t), show(default_of(f)), allowed, docs.get(f.name, "")))
    return rows, sections


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def render(root: type) -> str:
    lines = [
        "# Configuration reference",
        "",
        "<!-- Generated by tools/gen_config_reference.py from the configuration schema; do not edit.",
        "     tests/test_docs_reference.py fails when this page is out of date. -->",
        "",
        "Every key of the Hydra configuration (`python -m orchestrator ...`), grouped by section.",
        "The default is the schema's; the `conf/` groups (`scale=laptop` by default, experiments)",
        "override some of them, and `python -m orchestrator +experiment=wood --cfg job --resolve`",
        "prints the composed values. *Allowed* is what the validation answers when that key alone",
        "is set out of range, every other key at its default, so a bound that depends on another",
        "key (the bucket's bottom below its projection, a speed grid within the speed range) is",
        "shown at the other key's default. Keys without an entry are not range-checked by their",
        "section; the orchestrator's cross checks (docs/orchestrator.md) still apply.",
        "",
    ]
    queue = [("", root)]
    while queue:
        prefix, cls = queue.pop(0)
        rows, sections = walk(cls, prefix + "." if prefix else "")
        lib = library_class(cls)
        title = f"`{prefix}`" if prefix else "Top level"
        lines.append(f"## {title}")
        lines.append("")
        lead = docstring_entries(lib)[0]
        if lead and not _DERIVED.match(lead):
            lines += [lead, ""]
        if lib is not cls:
            lines += [f"Fields of `{lib.__module__}.{lib.__qualname__}`.", ""]
        if rows:
            lines.append("| key | type | default | allowed | description |")
            lines.append("|---|---|---|---|---|")
            for r in rows:
                lines.append(f"| `{_cell(r.key)}` | {_cell(r.type)} | `{_cell(r.default)}` | "
                             f"{_cell(r.allowed)} | {_cell(r.doc)} |")
            lines.append("")
        if sections:
            lines.append("Sections: " + ", ".join(f"`{k}`" for k, _ in sections) + ".")
            lines.append("")
        queue[0:0] = sections
    return "\n".join(lines).rstrip() + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true",
                        help="exit 1 (and write nothing) if the page is out of date")
    parser.add_argument("--out", type=Path, default=OUTPUT, help="where to write the page")
    args = parser.parse_args(argv)
    text = render(root_config())
    if args.check:
        current = args.out.read_text(encoding="utf-8") if args.out.exists() else ""
        if current != text:
            print(f"{args.out} is out of date: run python tools/gen_config_reference.py",
                  file=sys.stderr)
            return 1
        return 0
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_suffix(".md.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
