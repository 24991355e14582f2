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

from perifrac.errors import MISSING, CaseError, CaseErrors, CaseWarning
from perifrac.geometry.shapes import body_extent
from perifrac.manual import KEYS_PAGE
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
_YAML_TAG = "tag:yaml.org,2002:"
#: the safe loader's YAML types that no case is made of: ``!!set`` (read in hash order),
#: ``!!omap`` and ``!!pairs`` (which pydantic would take as lists), ``!!binary`` (as a
#: string) and ``!!timestamp``; refused by name. Any other tag outside a case's types
#: (``!!python/...``, ``!foo``) is left to the safe loader, which refuses it
_REFUSED_TAGS = frozenset(
    f"{_YAML_TAG}{t}" for t in ("set", "omap", "pairs", "binary", "timestamp")
)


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
        if node.tag in _REFUSED_TAGS:
            tag = node.tag.replace(_YAML_TAG, "!!")
            raise CaseError(
                self.where(path),
                f"line {node.start_mark.line + 1}",
                f"has the YAML tag {tag}; a case holds only mappings, lists, strings, "
                "numbers, booleans and null (quote a string)",
            )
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


def _shipped(path: str | Path) -> str:
    """The hint of a case file that is not there: the examples ship in the package, and
    the one its name names, if one does (``mode1_plate``, ``examples/mode1_plate.yaml``
    outside a checkout)."""
    from perifrac import examples

    stem = Path(path).name.removesuffix(examples.SUFFIX)
    close = difflib.get_close_matches(stem, examples.names(), n=1, cutoff=0.8)
    if not close:
        return "shipped examples: perifrac examples"
    return (
        f"shipped examples: perifrac examples (did you mean perifrac examples --copy . "
        f"{close[0]}?)"
    )


def _read_text(path: str | Path) -> str:
    """The text of a regular file of at most :data:`MAX_BYTES`; a FIFO, device or directory
    is refused without blocking (opened non-blocking, checked by fstat before reading)."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except FileNotFoundError as exc:
        why = f"must be a readable file ({exc.strerror}); {_shipped(path)}"
        raise CaseError("case", str(path), why) from None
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
    """The parts of a dotted ``--set`` key, list indices as ints: ASCII digits only
    (``str.isdigit`` also takes '²' and the Arabic-Indic digits, which ``int`` refuses or
    reads as an index)."""
    parts: list[str | int] = []
    for tok in re.split(r"\.|\[|\]", key):
        if tok == "":
            continue
        if tok.isascii() and tok.isdigit():
            parts.append(int(tok))
        elif any(c.isnumeric() and not c.isascii() for c in tok):
            raise CaseError(
                "--set",
                key,
                f"part {tok!r} holds a non-ASCII digit; a list index is written in the "
                "digits 0-9 and a key in ASCII",
            )
        else:
            parts.append(tok)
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


#: the names other codes, papers and textbooks give a key, by the key perifrac names it:
#: an unknown key that is one of them (compared without case, ``_`` and ``-``) is told the
#: key, where that key is allowed
ALIASES = {
    "youngs_modulus": ("E", "young", "youngs", "young_modulus", "elastic_modulus", "modulus"),
    "poissons_ratio": ("nu", "poisson", "poisson_ratio", "poissons"),
    "density": ("rho", "mass_density"),
    "fracture_energy": ("G0", "Gc", "Gf", "GIc", "G", "fracture_toughness", "toughness"),
    "tensile_strength": ("ft", "sigma_t", "fct", "strength", "tensile", "sigma_max"),
    "critical_stretch": ("s0", "sc", "stretch", "s_crit"),
    "horizon_factor": ("m", "horizon", "delta", "horizon_ratio"),
    "dx": ("h", "spacing", "grid_spacing", "particle_spacing", "dh", "lattice_spacing"),
    "thickness": ("t", "thick"),
    "dt": ("time_step", "timestep", "delta_t"),
    "steps": ("nsteps", "n_steps", "num_steps", "number_of_steps"),
    "boundary_conditions": ("bcs", "bc", "boundary", "supports", "loads"),
    "discretization": ("discretisation", "grid"),
}
_FROM_K = "from K_Ic, G0 = K_Ic^2 / E (plane stress) or K_Ic^2 (1 - nu^2) / E"
#: what an alias is told beside the key it means, or instead of one (``K_Ic`` names none)
ALIAS_NOTES = {
    "kic": f"give fracture_energy (G0, J/m^2): {_FROM_K}",
    "k1c": f"give fracture_energy (G0, J/m^2): {_FROM_K}",
    "kc": f"give fracture_energy (G0, J/m^2): {_FROM_K}",
    "toughness": f"G0, J/m^2; {_FROM_K}",
    "fracturetoughness": f"G0, J/m^2; {_FROM_K}",
    "horizon": "m, the horizon over dx",
    "delta": "m, the horizon over dx",
}
#: a key given where it is not allowed, and where it is
ELSEWHERE = {
    "poissons_ratio": "only with material.model: lps; the bond model's Poisson's ratio is "
    "fixed by the dimension (1/3 plane stress, 1/4 plane strain and 3D)",
}


def _plain(name: str) -> str:
    return re.sub(r"[_\- ]", "", name).lower()


_ALIAS_OF = {_plain(a): key for key, names in ALIASES.items() for a in (key, *names)}


def suggestion(name: str, allowed: list[str]) -> tuple[str | None, str]:
    """The key an unknown key ``name`` likely means among the keys ``allowed`` there, and
    the hint that says so (``""`` when none is close): a known alias first (``E``, ``nu``,
    ``rho``, ``G0``, ``ft``, ``K_Ic`` ...), then the closest spelling (``radus``)."""
    plain = _plain(str(name))
    note = ALIAS_NOTES.get(plain)
    key = _ALIAS_OF.get(plain)
    if key is not None and key in allowed:
        return key, f"; did you mean {key!r}{f' ({note})' if note else ''}?"
    if key in ELSEWHERE:
        return None, f"; {key!r} is allowed {ELSEWHERE[key]}"
    if key is None and note:
        return None, f"; {note}"
    by_plain = {_plain(k): k for k in allowed}
    if plain in by_plain:  # another case or separator: Youngs-Modulus
        return by_plain[plain], f"; did you mean {by_plain[plain]!r}?"
    close = difflib.get_close_matches(str(name), allowed, n=1)
    if close:
        return close[0], f"; did you mean {close[0]!r}?"
    return None, ""


def docs_topic(loc: tuple) -> str:
    """The ``perifrac docs`` topic of the section documenting the key at error location
    ``loc``: a top-level key's own section of :data:`KEYS_PAGE`, or its "Top level" table."""
    top = loc[0] if loc else None
    sections = set(Case.model_fields) - {"name", "dimension"}  # those two: the top table
    page = KEYS_PAGE
    return f"{page}#{top}" if len(loc) > 1 and top in sections else f"{page}#top-level"


def _unknown_key(loc: tuple, data: Any = None) -> tuple[str | None, str]:
    """What an unknown key is told: the key it likely means (or None) and the message."""
    meant, hint = suggestion(str(loc[-1]), allowed_keys(loc, data))
    return meant, f"unknown key{hint} (perifrac docs {docs_topic(loc)})"


def _problem(err: dict, data: dict) -> tuple[CaseError, str | None]:
    """One pydantic error as a CaseError, and for an unknown key the key it likely means."""
    loc = tuple(err["loc"])
    key = _location(loc, data)
    kind = err["type"]
    if kind == "extra_forbidden":
        meant, allowed = _unknown_key(loc, data)
        return CaseError(key, err.get("input"), allowed), meant
    if kind == "missing":
        return CaseError(key, MISSING, "is required"), None
    msg = err["msg"].removeprefix("Value error, ")
    value = err.get("input", _lookup(data, loc))
    if isinstance(value, dict) and kind.startswith("value_error"):
        value = {k: v for k, v in list(value.items())[:4]}
    return CaseError(key, value, msg[0].lower() + msg[1:] if msg else "is not allowed"), None


def _parent(key: str) -> str:
    return key.rpartition(".")[0]


def from_mapping(data: dict) -> Case:
    """Validate a raw mapping into a Case.

    Raises
    ------
    CaseError
        One problem; :class:`~perifrac.errors.CaseErrors` for several, one line each (one
        per key: pydantic's several errors of one key's union members are one problem). A
        required key that an unknown key beside it likely means (``E`` for
        ``youngs_modulus``, ``radus`` for ``radius``) is one problem, the unknown key's.
    """
    try:
        return Case.model_validate(data)
    except ValidationError as exc:
        found: dict[str, tuple[CaseError, str | None]] = {}
        for err in exc.errors():
            problem, meant = _problem(err, data)
            found.setdefault(problem.key, (problem, meant))
        meant_keys = {
            f"{_parent(key)}.{meant}" if _parent(key) else meant
            for key, (_, meant) in found.items()
            if meant is not None
        }
        problems = [
            p for key, (p, _) in found.items() if not (p.value is MISSING and key in meant_keys)
        ]
        if len(problems) == 1:
            raise problems[0] from None
        raise CaseErrors(problems) from None


#: below this Young's modulus, Pa, a case is likely in MPa or GPa: the softest solids
#: perifrac models (polymers) are above 1e8 Pa; rubbers are about 1e6 Pa
LOW_MODULUS = 1.0e6
#: below this density, kg/m^3, a case is likely in g/cm^3 or t/mm^3: the lightest foams
#: are about 10 kg/m^3 (water is 1000)
LOW_DENSITY = 10.0
#: fewer particles than this across a dimension cannot resolve bending or a gradient
MIN_ACROSS = 3


def _loads(case: Case, scaled: bool = True) -> bool:
    """Whether any condition moves the body: a nonzero force, traction, prescribed
    displacement or velocity, initial velocity, or a moving impactor; ``scaled`` False: only
    those the load factor does not scale (``scale: none``, a free impactor's start, an
    initial velocity)."""
    for bc in case.boundary_conditions:
        if not scaled and (bc.type == "velocity" or bc.scale == "load_factor"):
            continue  # a velocity condition is always scaled
        if bc.type == "displacement" and any(v for v in (bc.ux, bc.uy, bc.uz) if v is not None):
            return True
        if bc.type == "velocity" and any(v for v in (bc.vx, bc.vy, bc.vz) if v is not None):
            return True
        if bc.type == "force" and any(bc.total):
            return True
        if bc.type == "traction" and any(bc.traction):
            return True
    if any(any(s.velocity) for s in case.impactors if scaled or s.mass is not None):
        return True
    return any(any(ic.velocity) for ic in case.initial_conditions)


def _zero_factor(case: Case) -> bool:
    """Whether ``solver.load_factor`` is zero throughout: a constant 0, or a table of zeros
    (a ramp rises; left out, a quasi-static loading goes 0 -> 1 and a search picks its own)."""
    lf = getattr(case.solver, "load_factor", None)
    if lf is None or lf.type == "ramp":
        return False
    if lf.type == "constant":
        return lf.value == 0.0
    return all(p[1] == 0.0 for p in lf.points)


def _shown_factor(lf) -> dict:
    """A load factor's keys as a case gives them (its type, and what is not a default)."""
    return {"type": lf.type} | lf.model_dump(exclude_defaults=True)


def plausibility(case: Case) -> list[str]:
    """Warnings about a valid case that is likely wrong: units of E or density, fewer than
    :data:`MIN_ACROSS` particles across a dimension, nothing that loads it, or particles of
    a mesh or point file that no bond holds. Each is one line, ``key: got value; why``."""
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
    elif _zero_factor(case) and not _loads(case, scaled=False):
        out.append(
            f"solver.load_factor: got {_shown_factor(case.solver.load_factor)}; "
            "zero throughout, and it scales every load (none has scale: none), so nothing "
            "will move"
        )
    if g.mesh is not None or g.points is not None:  # a file's particles that no bond holds
        from perifrac.build.lattice import imported_doubts  # lazy: the build is heavy

        out += imported_doubts(case)
    return out


#: the keys that name a file of the body, read relative to the case file's folder
FILE_KEYS = ("mesh", "points")


def resolve_files(data: dict, folder: Path) -> None:
    """Make the relative paths of ``geometry.mesh``, ``geometry.points`` and
    ``output.reference_curve.file`` in a raw case mapping relative to ``folder`` (the case
    file's), in place, and absolute: the run directory's ``case.yaml`` names them so, and a
    resume reads them from there, whatever its working directory; other values are left to
    the schema's checks."""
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
        mapping[key] = os.path.abspath(folder / value)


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


def as_case(case: object, key: str = "case") -> Case:
    """The :class:`Case` a public entry point (``run_case``, ``build_model``) was given.

    Parameters
    ----------
    case
        A :class:`Case`, checked again: ``Case.model_copy(update=...)`` skips pydantic's
        validation, so a copy may hold what no case file could (``discretization: 5``);
        a mapping, validated as a case file's contents (:func:`from_mapping`: relative file
        paths are taken from the working directory); or the path of a case file, a ``str`` or
        ``os.PathLike`` (:func:`load_case`).
    key
        The argument's name in the error.

    Raises
    ------
    TypeError
        For anything else (None, a number ...).
    CaseError
        When the case is not valid.
    """
    if isinstance(case, Case):
        with warnings.catch_warnings():
            # pydantic's serializer warns of a field of the wrong type: the check below
            # names it as a CaseError
            warnings.simplefilter("ignore", UserWarning)
            data = case.model_dump(exclude_defaults=True)
        checked = from_mapping(data)
        return case if checked == case else checked
    if isinstance(case, dict):
        return from_mapping(case)
    if isinstance(case, str | os.PathLike):
        return load_case(case)
    raise TypeError(
        f"{key} must be a perifrac.Case, a mapping of a case or the path of a case file; "
        f"got {type(case).__name__}"
    )
