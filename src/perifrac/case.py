"""Case files: YAML in, a validated :class:`~perifrac.schema.Case` out.

YAML is read with the safe loader only, from a regular file of at most :data:`MAX_BYTES`.
The document is checked before anything is built from it: at most :data:`MAX_DEPTH` levels,
:data:`MAX_NODES` nodes once aliases are expanded, each key once per mapping, and integers of
at most :data:`MAX_INT_CHARS` characters. ``--set key.path=value`` overrides any key by its
dotted path (list items by index, ``probes.0.point`` or ``probes[0].point``); the value is
read as YAML (a scalar, or a flow sequence or mapping). Every failure becomes a one-line
:class:`CaseError`; a valid but implausible case gives :class:`~perifrac.errors.CaseWarning`
warnings (:func:`plausibility`).
"""

from __future__ import annotations

import difflib
import math
import os
import re
import stat
import types
import typing
import warnings
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError
from yaml.events import AliasEvent, CollectionEndEvent, CollectionStartEvent, ScalarEvent
from yaml.nodes import MappingNode, ScalarNode, SequenceNode

from perifrac.errors import MISSING, CaseError, CaseWarning
from perifrac.geometry.shapes import body_extent
from perifrac.schema import Case, MaterialSpec, material_schema


def _union_tags(annotation: Any, discriminator: str | None = None) -> set[str]:
    """The tags of the tagged unions in a field's type (``X | Y`` under a discriminator
    ``Field``, or inside a ``list``): each member's ``Literal`` values of the discriminator."""
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is typing.Annotated:
        found = (getattr(m, "discriminator", None) for m in args[1:])
        return _union_tags(args[0], next((d for d in found if d), discriminator))
    if discriminator is not None and origin in (typing.Union, types.UnionType):
        return {
            tag
            for member in args
            for tag in typing.get_args(member.model_fields[discriminator].annotation)
        }
    return set().union(*(_union_tags(a) for a in args))


def _tagged_fields(model: type[BaseModel], seen: set | None = None) -> dict[str, frozenset[str]]:
    """Field name -> the discriminator tags pydantic puts into error locations after it
    (after the list index for a list), for every tagged union in ``model`` and the models it
    holds; read from the schema, so a new solver or condition needs no entry here. ``seen``
    holds the models already visited (a region or a set spec holds lists of itself)."""
    seen = set() if seen is None else seen
    seen.add(model)
    out: dict[str, frozenset[str]] = {}
    for name, field in model.model_fields.items():
        tags = _union_tags(field.annotation, field.discriminator)
        if tags:
            out[name] = frozenset(tags)
        for sub in _models_in(field.annotation):
            if sub not in seen:
                out.update(_tagged_fields(sub, seen))
    return out


def _models_in(annotation: Any) -> list[type[BaseModel]]:
    """The pydantic models a type names, directly or inside unions, lists and dicts."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for a in typing.get_args(annotation) for m in _models_in(a)]


#: discriminator tags pydantic puts into error locations of tagged unions, by the field
#: holding the union (``solver``, ``boundary_conditions``)
_TAGGED = _tagged_fields(Case)

#: the largest case file read, bytes: the examples are under 4 kB; measured here, libyaml
#: reads a 300 kB file in 0.02 s (10 MB in about 0.6 s), PyYAML's pure-Python fallback in
#: 0.85 s (10 MB in about 30 s)
MAX_BYTES = 10 * 2**20
#: the deepest nesting read: the deepest key of a case is 5 levels down
#: (``sets.NAME.box.lower[0]``); 32 leaves room for flow-style values
MAX_DEPTH = 32
#: the most YAML nodes a case may hold once aliases are expanded: the examples hold about
#: 100; the largest case perifrac builds itself (verify's symmetric root, 200 boxed sets and
#: forces at dx = 1 mm) about 4300, counted with :class:`_Tree`
MAX_NODES = 200_000
#: the most characters of an integer: 2**63 has 19 digits; a longer one is refused before
#: Python converts it (which fails above 4300 digits and is slow well before)
MAX_INT_CHARS = 24

_INT_TAG = "tag:yaml.org,2002:int"
_MERGE_TAG = "tag:yaml.org,2002:merge"


class _CaseLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """The safe loader (libyaml's parser where PyYAML has it: megabytes in a fraction of a
    second), also reading ``1e6`` and ``2.2e-5`` as floats (YAML 1.2 style); PyYAML's
    YAML 1.1 rules would read them as strings."""


def _check_events(text: str, key: str) -> None:
    """Refuse nesting beyond :data:`MAX_DEPTH` and more than :data:`MAX_NODES` nodes from the
    event stream, before a node tree (whose composer recurses) is built."""
    loader = _CaseLoader(text)
    depth = nodes = 0
    try:
        while loader.check_event():
            event = loader.get_event()
            if isinstance(event, CollectionStartEvent):
                depth += 1
            elif isinstance(event, CollectionEndEvent):
                depth -= 1
                continue
            elif not isinstance(event, ScalarEvent | AliasEvent):
                continue
            nodes += 1
            if depth > MAX_DEPTH or nodes > MAX_NODES:
                what = (
                    f"nests deeper than {MAX_DEPTH} levels"
                    if depth > MAX_DEPTH
                    else f"holds more than {MAX_NODES} values"
                )
                line = f"line {event.start_mark.line + 1}"
                raise CaseError(key, line, f"{what}; a case needs far less")
    finally:
        loader.dispose()


_CaseLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


class _Tree:
    """Checks of a composed YAML tree before it is constructed: nodes with aliases expanded
    (memoised per node, so an alias bomb costs its size, not its expansion), recursive
    aliases, duplicate keys and oversized integers; errors name the dotted key."""

    def __init__(self, key: str):
        self.key = key
        self.sizes: dict[int, int] = {}
        self.open: set[int] = set()

    def where(self, path: str) -> str:
        return path or self.key

    def size(self, node, path: str) -> int:
        ident = id(node)
        if ident in self.sizes:
            return self.sizes[ident]
        if ident in self.open:
            raise CaseError(
                self.where(path), f"line {node.start_mark.line + 1}", "must not contain itself"
            )
        self.open.add(ident)
        n = 1
        if isinstance(node, MappingNode):
            seen: dict[object, int] = {}
            for k, v in node.value:
                name = k.value if isinstance(k, ScalarNode) else None
                sub = f"{path}.{name}" if path else str(name)
                if isinstance(k, ScalarNode) and k.tag != _MERGE_TAG:
                    line = k.start_mark.line + 1
                    if (k.tag, name) in seen:
                        raise CaseError(
                            sub,
                            f"lines {seen[k.tag, name]} and {line}",
                            "a key may be given only once",
                        )
                    seen[k.tag, name] = line
                n += self.size(k, sub) + self.size(v, sub)
        elif isinstance(node, SequenceNode):
            for i, item in enumerate(node.value):
                n += self.size(item, f"{path}[{i}]")
        elif node.tag == _INT_TAG and len(node.value) > MAX_INT_CHARS:
            raise CaseError(
                self.where(path),
                node.value,
                f"an integer may have at most {MAX_INT_CHARS} characters",
            )
        if n > MAX_NODES:
            raise CaseError(
                self.where(path),
                f"line {node.start_mark.line + 1}",
                f"expands to more than {MAX_NODES} values (aliases counted); "
                "a case needs far less",
            )
        self.open.discard(ident)
        self.sizes[ident] = n
        return n


def _load(text: str, key: str = "case"):
    """The YAML document in ``text``, after the checks of :class:`_Tree`; ``key`` names the
    text in errors (``case`` or a ``--set`` key)."""
    _check_events(text, key)
    loader = _CaseLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _Tree(key).size(node, "" if key == "case" else key)
        return loader.construct_document(node)
    finally:
        loader.dispose()


def _read_text(path: str | Path) -> str:
    """The text of a regular file of at most :data:`MAX_BYTES`; a FIFO, device or directory
    is refused without blocking (opened non-blocking, checked by fstat before reading)."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as exc:
        raise CaseError("case", str(path), f"must be a readable file ({exc.strerror})") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise CaseError(
                "case", str(path), "must be a regular file (not a directory, FIFO or device)"
            )
        if info.st_size > MAX_BYTES:
            raise CaseError(
                "case",
                str(path),
                f"is {info.st_size / 2**20:.1f} MB; a case file may have at most "
                f"{MAX_BYTES / 2**20:.0f} MB",
            )
        with os.fdopen(fd, "rb", closefd=False) as f:
            raw = f.read(MAX_BYTES + 1)
    except OSError as exc:
        raise CaseError("case", str(path), f"must be a readable file ({exc.strerror})") from None
    finally:
        os.close(fd)
    if len(raw) > MAX_BYTES:
        raise CaseError(
            "case", str(path), f"a case file may have at most {MAX_BYTES / 2**20:.0f} MB"
        )
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise CaseError("case", str(path), "must be UTF-8 text") from None


def read_yaml(path: str | Path) -> dict:
    """The raw mapping of a case file."""
    text = _read_text(path)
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
        value = _load(raw, key.strip())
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
    if i == 0:
        return False
    above = loc[i - 1]
    if isinstance(above, int):  # an item of a list of tagged unions
        above = loc[i - 2] if i >= 2 else None
    return loc[i] in _TAGGED.get(above, ())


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


def _unwrap(tp: Any) -> Any:
    """``tp`` without ``Annotated`` and without ``None`` in an optional."""
    while True:
        origin = typing.get_origin(tp)
        if origin is typing.Annotated:
            tp = typing.get_args(tp)[0]
        elif origin in (typing.Union, types.UnionType):
            members = [a for a in typing.get_args(tp) if a is not type(None)]
            if len(members) != 1:
                return tp
            tp = members[0]
        else:
            return tp


def _is_model(tp: Any) -> bool:
    return isinstance(tp, type) and issubclass(tp, BaseModel)


def _inner(tp: Any, part: str | int) -> Any:
    """The type one step of an error location below ``tp`` (None where unknown)."""
    tp = _unwrap(tp)
    origin = typing.get_origin(tp)
    if origin is list:
        return typing.get_args(tp)[0]
    if origin is dict:
        return typing.get_args(tp)[1]
    if origin in (typing.Union, types.UnionType):  # a tagged union: the tag names the member
        for member in typing.get_args(tp):
            field = member.model_fields.get("type") if _is_model(member) else None
            if field is not None and part in typing.get_args(field.annotation):
                return member
        return None
    if _is_model(tp) and part in tp.model_fields:
        return tp.model_fields[part].annotation
    return None


def allowed_keys(loc: tuple, data: Any = None) -> list[str]:
    """The keys the model at pydantic error location ``loc`` (its last part the key) allows;
    the material's schema is the one its ``model`` in the raw mapping ``data`` names."""
    tp: Any = Case
    node = data
    for part in loc[:-1]:
        tp = _inner(tp, part)
        if tp is None:
            return []
        node = _lookup(node, (part,))
    tp = _unwrap(tp)
    if tp is MaterialSpec:  # the tagged union of the material registry
        tp = material_schema(node) or tp
    return list(tp.model_fields) if _is_model(tp) else []


def _unknown_key(loc: tuple, data: Any = None) -> str:
    """What an unknown key is told: the closest allowed key, if one is close."""
    close = difflib.get_close_matches(str(loc[-1]), allowed_keys(loc, data), n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    return f"unknown key{hint} (see docs/case-files.md)"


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
            raise CaseError(key, err.get("input"), _unknown_key(loc, data)) from None
        if kind == "missing":
            raise CaseError(key, MISSING, "is required") from None
        msg = err["msg"].removeprefix("Value error, ")
        value = err.get("input", _lookup(data, loc))
        if isinstance(value, dict) and kind.startswith("value_error"):
            value = {k: v for k, v in list(value.items())[:4]}
        raise CaseError(
            key, value, msg[0].lower() + msg[1:] if msg else "is not allowed"
        ) from None


#: below this Young's modulus, Pa, a case is likely in MPa or GPa: the softest solids
#: perifrac models (polymers) are above 1e8 Pa; rubbers are about 1e6 Pa
LOW_MODULUS = 1.0e6
#: below this density, kg/m^3, a case is likely in g/cm^3 or t/mm^3: the lightest foams
#: are about 10 kg/m^3 (water is 1000)
LOW_DENSITY = 10.0
#: fewer particles than this across a dimension cannot resolve bending or a gradient
MIN_ACROSS = 3


def _loads(case: Case) -> bool:
    """Whether any condition moves the body: a nonzero force, traction, prescribed
    displacement or velocity, initial velocity, or a moving impactor."""
    for bc in case.boundary_conditions:
        if bc.type == "displacement" and any(v for v in (bc.ux, bc.uy, bc.uz) if v is not None):
            return True
        if bc.type == "velocity" and any(v for v in (bc.vx, bc.vy, bc.vz) if v is not None):
            return True
        if bc.type == "force" and any(bc.total):
            return True
        if bc.type == "traction" and any(bc.traction):
            return True
    if any(any(s.velocity) for s in case.impactors):
        return True
    return any(any(ic.velocity) for ic in case.initial_conditions)


def plausibility(case: Case) -> list[str]:
    """Warnings about a valid case that is likely wrong: units of E or density, fewer than
    :data:`MIN_ACROSS` particles across a dimension, or nothing that loads it. Each is one
    line, ``key: got value; why``."""
    out = []
    mat = case.material
    if mat.youngs_modulus < LOW_MODULUS:
        out.append(
            f"material.youngs_modulus: got {mat.youngs_modulus:g}; below {LOW_MODULUS:g} Pa, "
            "is it in MPa or GPa? (E is in Pa)"
        )
    if mat.density < LOW_DENSITY:
        out.append(
            f"material.density: got {mat.density:g}; below {LOW_DENSITY:g} kg/m^3, "
            "is it in g/cm^3? (density is in kg/m^3)"
        )
    dx = case.discretization.dx
    g = case.geometry
    key = "geometry.size" if g.size is not None else "geometry.region bounding box"
    if g.polygon is not None:
        key = "geometry.polygon bounding box"
    extent = [] if g.mesh is not None or g.points is not None else body_extent(g, case.dim)
    for a, size in enumerate(extent):  # a mesh's or point file's spacing is its own
        across = size / dx
        if across < MIN_ACROSS:
            out.append(
                f"{key}[{a}]: got {size:g}; {math.floor(across + 1e-9)} particles "
                f"across at dx = {dx:g} m, fewer than {MIN_ACROSS}"
            )
    if not _loads(case):
        out.append(
            "boundary_conditions: got no load; no force, traction, nonzero displacement, "
            "initial velocity or moving impactor, so nothing will move"
        )
    return out


#: the keys that name a file of the body, read relative to the case file's folder
FILE_KEYS = ("mesh", "points")


def resolve_files(data: dict, folder: Path) -> None:
    """Make the relative paths of ``geometry.mesh``, ``geometry.points`` and
    ``output.reference_curve.file`` in a raw case mapping relative to ``folder`` (the case
    file's), in place; other values are left to the schema's checks."""
    output = data.get("output")
    reference = output.get("reference_curve") if isinstance(output, dict) else None
    if isinstance(reference, dict):
        _resolve(reference, "file", folder)
    geometry = data.get("geometry")
    if not isinstance(geometry, dict):
        return
    for key in FILE_KEYS:
        _resolve(geometry, key, folder)


def _resolve(mapping: dict, key: str, folder: Path) -> None:
    value = mapping.get(key)
    if isinstance(value, str) and value and not Path(value).is_absolute():
        mapping[key] = os.path.normpath(str(folder / value))


def load_case(path: str | Path, overrides: list[str] | tuple[str, ...] | str = ()) -> Case:
    """Read, override and validate a case file; each line of :func:`plausibility` is
    issued as a :class:`~perifrac.errors.CaseWarning`.

    Parameters
    ----------
    path
        The YAML case file.
    overrides
        ``key.path=value`` assignments, applied in order; a single string is one assignment.
    """
    if isinstance(overrides, str):
        overrides = (overrides,)
    elif not isinstance(overrides, list | tuple):
        raise TypeError(
            f"overrides must be a list of 'key=value' strings, got {type(overrides).__name__}"
        )
    data = read_yaml(path)
    for assignment in overrides:
        if not isinstance(assignment, str):
            raise TypeError(f"each override must be a 'key=value' string, got {assignment!r}")
        override(data, assignment)
    data.setdefault("name", Path(path).stem)
    resolve_files(data, Path(path).parent)
    case = from_mapping(data)
    for line in plausibility(case):
        warnings.warn(line, CaseWarning, stacklevel=2)
    return case
