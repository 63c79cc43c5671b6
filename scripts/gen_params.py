"""Generates ``python/pneu/params.py`` from the Rust parameter structs of pneu-core.

The field list, types and docs come from the Rust source (``pub struct XParams<T>`` and the
``///`` comments of its fields), the defaults from the compiled module
(``pneu._pneu.default_params``), so both sides share one definition. The test suite checks
that the committed file is what this script writes (``tests/test_params.py``).

Usage: ``python scripts/gen_params.py`` (writes) or ``python scripts/gen_params.py --check``.
"""

from __future__ import annotations

import json
import re
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CORE = ROOT / "crates" / "pneu-core" / "src"
OUT = ROOT / "python" / "pneu" / "params.py"

# (Python class, Rust struct, default_params kind or None when only nested), in dependency order
CLASSES = [
    ("CylinderParams", "CylinderParams", "cylinder"),
    ("NozzleParams", "NozzleParams", "nozzle"),
    ("ServovalveParams", "ServovalveParams", "servovalve"),
    ("SpringParams", "SpringParams", "spring"),
    ("PredictorParams", "PredictorParams", "predictor"),
    ("PidParams", "PidParams", None),
    ("BacksteppingParams", "BacksteppingParams", "backstepping"),
    ("PredictiveParams", "PredictiveParams", "predictive"),
    ("PidSpringParams", "PidSpringParams", "pid_spring"),
]


def _clean(doc: str) -> str:
    """Rustdoc markup to reStructuredText: escaped brackets, intra-doc links, code spans."""
    doc = doc.replace("\\[", "[").replace("\\]", "]")
    doc = re.sub(r"\[`([^`]+)`\](\([^)]*\))?", r"\1", doc)  # [`Foo`] or [`Foo`](path) -> Foo
    doc = re.sub(r"(?<!`)`([^`]+)`(?!`)", r"``\1``", doc)  # `x` -> ``x``
    doc = doc.replace("*Assumption:*", "Assumption:")
    return doc


def _struct(name: str) -> tuple[str, list[tuple[str, str, str]], str]:
    """``(struct doc, [(field, rust type, doc)], file)`` of ``pub struct name<T>``."""
    for path in sorted(CORE.rglob("*.rs")):
        src = path.read_text()
        m = re.search(rf"((?:^\s*(?:///[^\n]*|#\[[^\n]*\])\n)*)pub struct {name}<T> \{{\n(.*?)\n\}}", src, re.S | re.M)
        if not m:
            continue
        head = "\n".join(ln.strip()[3:].strip() for ln in m.group(1).splitlines() if ln.strip().startswith("///"))
        fields: list[tuple[str, str, str]] = []
        doc: list[str] = []
        for line in m.group(2).splitlines():
            s = line.strip()
            if s.startswith("///"):
                doc.append(s[3:].strip())
            elif s.startswith("pub "):
                f = re.match(r"pub (\w+): (.+),$", s)
                assert f, s
                fields.append((f.group(1), f.group(2), "\n".join(doc).strip()))
                doc = []
        return head, fields, str(path.relative_to(ROOT))
    raise SystemExit(f"gen_params: no `pub struct {name}<T>` in {CORE}")


def _enum(name: str) -> list[str] | None:
    """The JSON forms of ``pub enum name``'s variants, each with its doc, or ``None``."""
    for path in sorted(CORE.rglob("*.rs")):
        m = re.search(rf"pub enum {name}(?:<T>)? \{{\n(.*?)\n\}}", path.read_text(), re.S)
        if not m:
            continue
        out, doc = [], []
        for v in re.finditer(r"((?:\s*///[^\n]*\n)*)\s*(\w+)(\s*\{(.*?)\})?,", m.group(1), re.S):
            doc = " ".join(ln.strip()[3:].strip() for ln in v.group(1).splitlines() if ln.strip().startswith("///"))
            if v.group(3):
                fields = re.findall(r"(\w+): T", v.group(4))
                form = '{"%s": {%s}}' % (v.group(2), ", ".join(f'"{f}": float' for f in fields))
            else:
                form = f'"{v.group(2)}"'
            out.append(f"``{form}``: {doc}")
        return out
    return None


def _type(rust: str, classes: set[str]) -> tuple[str, str | None]:
    """The Python annotation of a Rust field type, and the nested class if it is one."""
    base = rust.split("<")[0]
    if base in classes:
        return base, base
    if rust == "T":
        return "float", None
    if rust == "Option<T>":
        return "Optional[float]", None
    if rust in ("u32", "usize", "u8", "u16", "u64"):
        return "int", None
    if rust == "bool":
        return "bool", None
    return "Any", None


def _paragraphs(doc: str, indent: str, width: int = 92) -> list[str]:
    out: list[str] = []
    for i, para in enumerate(doc.split("\n\n")):
        if i:
            out.append("")
        out += textwrap.wrap(" ".join(para.split()), width=width - len(indent), initial_indent=indent,
                             subsequent_indent=indent, break_on_hyphens=False) or [indent.rstrip()]
    return out


def generate() -> str:
    from pneu import _pneu

    names = {c for c, _, _ in CLASSES}
    defaults: dict[str, dict] = {}
    for cls, _, kind in CLASSES:
        if kind:
            defaults[cls] = json.loads(_pneu.default_params(kind))
    lines = [
        '"""Parameter dataclasses of pneu-core\'s models and controllers (SI units; pressures',
        "absolute Pa). Generated by ``scripts/gen_params.py`` from the Rust definitions: the",
        "fields, their documentation and defaults are those of the Rust structs; do not edit.",
        "",
        "Each class is a plain dataclass: change fields (``dataclasses.replace`` or assignment), then",
        "pass it to a controller or model. An unknown field is refused with ``AttributeError``",
        "naming the known ones; an invalid value with ``ValueError`` naming the parameter and its",
        'bound, when the controller or model is built.',
        '"""',
        "",
        "# generated file: edit the Rust docs or scripts/gen_params.py instead",
        "from __future__ import annotations",
        "",
        "import dataclasses",
        "import json",
        "from typing import Any, Optional",
        "",
        "__all__ = [" + ", ".join(f'"{c}"' for c, _, _ in CLASSES) + ', "to_json"]',
        "",
        "",
        "class _Params:",
        '    """Refuses unknown attributes, so that a misspelled field is an error, not a no-op."""',
        "",
        "    __dataclass_fields__: dict[str, Any]",
        "",
        "    def __setattr__(self, name: str, value: Any) -> None:",
        "        if name not in self.__dataclass_fields__:",
        "            known = \", \".join(self.__dataclass_fields__)",
        "            raise AttributeError(f\"{type(self).__name__} has no field {name!r}; its fields are {known}\")",
        "        object.__setattr__(self, name, value)",
        "",
    ]
    # nested defaults: the parent's JSON has the child's default under the field name
    for cls, rust, _ in CLASSES:
        doc, fields, path = _struct(rust)
        if cls not in defaults:
            parent = next(c for c, r, _ in CLASSES if c in defaults and any(_type(t, names)[1] == cls for _, t, _ in _struct(r)[1]))
            key = next(f for f, t, _ in _struct(next(r for c, r, _ in CLASSES if c == parent))[1] if _type(t, names)[1] == cls)
            defaults[cls] = defaults[parent][key]
        d = defaults[cls]
        assert [f for f, _, _ in fields] == list(d), (cls, [f for f, _, _ in fields], list(d))
        lines += ["", "@dataclasses.dataclass", f"class {cls}(_Params):"]
        body = _paragraphs(_clean(doc), "    ")
        body[0] = '    """' + body[0].lstrip()
        lines += body
        lines += ["", f"    Rust: ``{rust}`` in ``{path}``.", "", "    Parameters", "    ----------"]
        for f, t, fdoc in fields:
            ann, nested = _type(t, names)
            shown = f"{nested}()" if nested else repr(d[f])
            lines.append(f"    {f} : {ann}, default {shown}")
            lines += _paragraphs(_clean(fdoc) or "(undocumented)", "        ")
            variants = _enum(t.split("<")[0]) if ann == "Any" else None
            if variants:
                lines += ["", "        One of:", ""]
                for v in variants:
                    lines += textwrap.wrap(_clean(v).replace("````", "``"), width=84, initial_indent="        - ",
                                           subsequent_indent="          ", break_on_hyphens=False)
                lines.append("")
        lines.append('    """')
        lines.append("")
        for f, t, _ in fields:
            ann, nested = _type(t, names)
            v = d[f]
            if nested:
                lines.append(f"    {f}: {ann} = dataclasses.field(default_factory={nested})")
            elif isinstance(v, (dict, list)):
                lines.append(f"    {f}: {ann} = dataclasses.field(default_factory=lambda: json.loads({json.dumps(json.dumps(v))}))")
            else:
                lines.append(f"    {f}: {ann} = {v!r}")
        lines.append("")
    lines += [
        "",
        "def to_json(params: Any) -> str:",
        '    """The JSON the Rust side parses (strict: unknown fields are errors there too)."""',
        "    if not isinstance(params, _Params) or not dataclasses.is_dataclass(params):",
        '        raise TypeError(f"expected a pneu.params dataclass, got {type(params).__name__}")',
        "    return json.dumps(dataclasses.asdict(params), allow_nan=True)",
        "",
    ]
    return "\n".join(lines)


def main() -> int:
    text = generate()
    if "--check" in sys.argv:
        if OUT.read_text() != text:
            print(f"{OUT} is not what scripts/gen_params.py generates; run it and commit the result", file=sys.stderr)
            return 1
        return 0
    OUT.write_text(text)
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
