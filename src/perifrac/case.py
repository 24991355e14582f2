"""Case files: YAML in, a validated :class:`~perifrac.schema.Case` out.

YAML is read with the safe loader only. ``--set key.path=value`` overrides any key by its
dotted path (list items by index, ``probes.0.point`` or ``probes[0].point``); the value is
read as YAML (a scalar, or a flow sequence or mapping). Every failure becomes a one-line
:class:`CaseError`.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from perifrac.errors import MISSING, CaseError
from perifrac.schema import Case

#: discriminator tags pydantic puts into error locations of tagged unions
_UNION_TAGS = {"explicit", "damped", "adr", "static", "displacement", "force", "traction"}


class _CaseLoader(yaml.SafeLoader):
    """The safe loader, also reading ``1e6`` and ``2.2e-5`` as floats (YAML 1.2 style);
    PyYAML's YAML 1.1 rules would read them as strings."""


_CaseLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def _load(text: str):
    return yaml.load(text, Loader=_CaseLoader)  # noqa: S506 - a SafeLoader subclass


def read_yaml(path: str | Path) -> dict:
    """The raw mapping of a case file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise CaseError("case", str(path), f"must be a readable file ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise CaseError("case", str(path), "must be UTF-8 text") from None
    try:
        data = _load(text)
    except yaml.YAMLError as exc:
        where = getattr(exc, "problem_mark", None)
        line = f" at line {where.line + 1}" if where is not None else ""
        raise CaseError("case", str(path), f"must be valid YAML (parse error{line})") from None
    if not isinstance(data, dict):
        raise CaseError("case", str(path), "must hold a mapping of keys at the top level")
    return data


def _split(key: str) -> list[str | int]:
    parts: list[str | int] = []
    for tok in re.split(r"\.|\[|\]", key):
        if tok == "":
            continue
        parts.append(int(tok) if tok.isdigit() else tok)
    return parts


def override(data: dict, assignment: str) -> dict:
    """Apply one ``key.path=value`` assignment to a raw case mapping (in place) and return it."""
    if "=" not in assignment:
        raise CaseError("--set", assignment, "must look like key.path=value")
    key, raw = assignment.split("=", 1)
    parts = _split(key.strip())
    if not parts:
        raise CaseError("--set", assignment, "needs a key before '='")
    try:
        value = _load(raw)
    except yaml.YAMLError:
        raise CaseError(key, raw, "must be a YAML scalar or flow sequence") from None
    node: Any = data
    for i, part in enumerate(parts[:-1]):
        nxt = parts[i + 1]
        if isinstance(part, int):
            if not isinstance(node, list) or part >= len(node):
                raise CaseError(key, raw, f"index {part} is out of range")
            node = node[part]
            continue
        if not isinstance(node, dict):
            raise CaseError(key, raw, f"{part!r} is not inside a mapping")
        if part not in node or node[part] is None:
            node[part] = [] if isinstance(nxt, int) else {}
        node = node[part]
    last = parts[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise CaseError(key, raw, f"index {last} is out of range")
        node[last] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        raise CaseError(key, raw, f"{last!r} is not inside a mapping")
    return data


def _is_tag(loc: tuple, i: int) -> bool:
    """Whether loc[i] is the tag pydantic inserts for a tagged union (solver, conditions)."""
    if loc[i] not in _UNION_TAGS or i == 0:
        return False
    if loc[i - 1] == "solver":
        return True
    return isinstance(loc[i - 1], int) and i >= 2 and loc[i - 2] == "boundary_conditions"


def _location(loc: tuple, data: Any) -> str:
    """Dotted key of an error location; pydantic's own markers (union members such as
    ``list[...]`` or ``function-after[...]``) are told from keys by walking the input."""
    out = ""
    node = data
    for i, p in enumerate(loc):
        if _is_tag(loc, i):
            continue
        if isinstance(p, int) and isinstance(node, list):
            out += f"[{p}]"
            node = node[p] if p < len(node) else None
        elif isinstance(node, dict) and p in node:
            out += ("." if out else "") + str(p)
            node = node[p]
        elif i == len(loc) - 1 and isinstance(node, dict | type(None)) and isinstance(p, str):
            out += ("." if out else "") + p  # a missing key
        # else: a marker, not a key
    return out or "case"


def _lookup(data: Any, loc: tuple) -> Any:
    node = data
    for i, p in enumerate(loc):
        if _is_tag(loc, i):
            continue
        try:
            node = node[p]
        except (KeyError, IndexError, TypeError):
            return None
    return node


def from_mapping(data: dict) -> Case:
    """Validate a raw mapping into a Case; the first problem becomes a CaseError."""
    try:
        return Case.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = tuple(err["loc"])
        key = _location(loc, data)
        kind = err["type"]
        if kind == "extra_forbidden":
            raise CaseError(key, err.get("input"), "unknown key; see docs/case-files.md") from None
        if kind == "missing":
            raise CaseError(key, MISSING, "is required") from None
        msg = err["msg"].removeprefix("Value error, ")
        value = err.get("input", _lookup(data, loc))
        if isinstance(value, dict) and kind.startswith("value_error"):
            value = {k: v for k, v in list(value.items())[:4]}
        raise CaseError(
            key, value, msg[0].lower() + msg[1:] if msg else "is not allowed"
        ) from None


def load_case(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> Case:
    """Read, override and validate a case file."""
    data = read_yaml(path)
    for assignment in overrides:
        override(data, assignment)
    data.setdefault("name", Path(path).stem)
    return from_mapping(data)
