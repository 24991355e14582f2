"""The case description: every key a case file may hold, validated by pydantic.

The YAML keys and the Python keywords are the same: ``Case(**yaml.safe_load(f))`` is the model
a case file describes, and ``Case(**case.model_dump())`` and
``Case.model_validate_json(case.model_dump_json())`` give the case back. ``docs/case-files.md``
documents every key.

Numbers and switches are strict: a float key takes a float or an int (``dx: 1``), never a
bool or a string (``dx: true``, ``steps: '2000'``); an int key takes only an int.
"""

from __future__ import annotations

import math
import re
import typing
from typing import Annotated, ClassVar, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PlainValidator,
    SerializeAsAny,
    StrictBool,
    ValidationError,
    field_validator,
    model_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError

from perifrac.choices import KERNEL_NAMES, PARTIAL_VOLUME_RULES, SURFACE_CORRECTIONS

PositiveFloat = Annotated[float, Field(gt=0.0, allow_inf_nan=False, strict=True)]
FiniteFloat = Annotated[float, Field(allow_inf_nan=False, strict=True)]
Side = Literal["left", "right", "bottom", "top", "back", "front"]
Vector = list[FiniteFloat]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class HoleSpec(Strict):
    center: Vector
    radius: PositiveFloat
    axis: Literal["x", "y", "z"] | None = None


class CrackSpec(Strict):
    """Two end points (2D segment) or three corners p0, p1, p2 (3D parallelogram).

    ``tip``: ``cut`` (the paper's: every bond across the crack is left out) or ``grown``: the
    last ``growth`` metres before the tip (the second point in 2D; the edge through p1 along
    p2 - p0 in 3D) are broken bond by bond in the specimen itself, as a crack that has
    propagated there (:mod:`perifrac.build.growth`; default growth: two horizons).
    """

    points: list[Vector]
    tip: Literal["cut", "grown"] = "cut"
    growth: PositiveFloat | None = None

    @model_validator(mode="after")
    def _growth_of_grown(self):
        if self.growth is not None and self.tip != "grown":
            raise ValueError("growth is the length of a grown tip: give it with tip: grown")
        return self


class Box(Strict):
    lower: Vector
    upper: Vector


class Ball(Strict):
    center: Vector
    radius: PositiveFloat


class CylinderSpec(Strict):
    """A finite cylinder: centre at mid-length, radius, axis and length along it."""

    center: Vector
    radius: PositiveFloat
    axis: Literal["x", "y", "z"]
    length: PositiveFloat


class ExtrusionSpec(Strict):
    """A polygon in the xy plane extruded along z over ``z: [z0, z1]``."""

    polygon: list[Vector]
    z: Vector


#: the primitives and the operations of a region, in the order of the one-key check
REGION_PRIMITIVES = ("box", "polygon", "circle", "sphere", "cylinder", "extrusion")
REGION_OPERATIONS = ("union", "intersection", "difference")


class RegionSpec(Strict):
    """Exactly one key: a primitive, or an operation over a list of regions (``difference``:
    the first minus the others). ``perifrac.geometry.shapes`` gives it its meaning."""

    box: Box | None = None
    polygon: list[Vector] | None = None
    circle: Ball | None = None
    sphere: Ball | None = None
    cylinder: CylinderSpec | None = None
    extrusion: ExtrusionSpec | None = None
    union: Annotated[list[RegionSpec], Field(min_length=1)] | None = None
    intersection: Annotated[list[RegionSpec], Field(min_length=1)] | None = None
    difference: Annotated[list[RegionSpec], Field(min_length=2)] | None = None

    @model_validator(mode="after")
    def _one_key(self):
        keys = REGION_PRIMITIVES + REGION_OPERATIONS
        given = [k for k in keys if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of {', '.join(keys)} (got {given or 'none'})")
        return self

    def key(self) -> str:
        """The one key given."""
        return next(
            k for k in REGION_PRIMITIVES + REGION_OPERATIONS if getattr(self, k) is not None
        )


#: the keys that give a case's body, exactly one of them
BODY_KEYS = ("size", "polygon", "region", "mesh", "points")


class Geometry(Strict):
    """The body: the box ``size`` at ``origin`` (the default form), a ``polygon`` (2D short
    form of ``region: {polygon: ...}``), a ``region``, or particles read from a ``mesh`` file
    or a ``points`` file (:mod:`perifrac.geometry.imported`; a relative path is read from the
    case file's folder); exactly one of the five."""

    origin: Vector | None = None
    size: list[PositiveFloat] | None = None
    polygon: list[Vector] | None = None
    region: RegionSpec | None = None
    mesh: Annotated[str, Field(min_length=1)] | None = None
    points: Annotated[str, Field(min_length=1)] | None = None
    thickness: PositiveFloat = 1.0
    fictitious_layers: list[Side] = []
    holes: list[HoleSpec] = []
    cracks: list[CrackSpec] = []
    # uniform random lattice offsets of up to perturbation * dx per axis; below 1/2 each
    # particle stays inside its own lattice cell (docs/case-files.md#geometry)
    perturbation: Annotated[float, Field(ge=0.0, lt=0.5, allow_inf_nan=False, strict=True)] = 0.0
    seed: Annotated[int, Field(ge=0, strict=True)] = 0

    @model_validator(mode="after")
    def _one_body(self):
        given = [k for k in BODY_KEYS if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of {', '.join(BODY_KEYS)} (got {given or 'none'})")
        if self.origin is not None and self.size is None:
            raise ValueError(
                "origin is the corner of the size box; a polygon's or region's lattice starts "
                "at its bounding box's lower corner, and a mesh or point file has its own "
                "coordinates"
            )
        return self


class Discretization(Strict):
    dx: PositiveFloat
    horizon_factor: Annotated[float, Field(ge=1.0, le=10.0, allow_inf_nan=False, strict=True)] = (
        3.0
    )


class CriticalStretch(Strict):
    # calibrated: the paper's s0 divided by the toughness factor of the K-field problem
    # (perifrac.material.toughness), so that the crack tip breaks at sqrt(E' G0)
    source: Literal["paper", "energy", "strength", "value", "calibrated", "none"] = "energy"
    value: PositiveFloat | None = None

    @model_validator(mode="after")
    def _value_given(self):
        if self.source == "value" and self.value is None:
            raise ValueError("source 'value' needs critical_stretch.value")
        return self


class DamageSpec(Strict):
    """How bonds lose their force (perifrac.damage): ``brittle``, the paper's Eq. (6) with
    s0 of ``material.critical_stretch``; or a softening law (perifrac.damage.softening), linear
    up to the elastic-limit stretch s_y, then softening to zero at s_c. A softening law's s_y
    is calibrated so that the lattice's uniaxial stress-strain curve peaks at
    ``material.tensile_strength`` and its s_c so that a bond dissipates the energy that makes
    ``material.fracture_energy`` per unit crack area, unless given here."""

    law: Literal["brittle", "bilinear", "trilinear", "exponential"] = "brittle"
    elastic_limit: PositiveFloat | None = None
    critical_stretch: PositiveFloat | None = None
    # trilinear: the knee's force over the peak force and its place in the softening branch,
    # (s_k - s_y) / (s_c - s_y); None: Petersson's (1/3, 2/9)
    knee: tuple[PositiveFloat, PositiveFloat] | None = None
    # exponential: the decay k of exp(-k x); None: Hordijk's 6.93
    decay: PositiveFloat | None = None

    @model_validator(mode="after")
    def _law_keys(self):
        given = [k for k in ("elastic_limit", "critical_stretch", "knee", "decay")
                 if getattr(self, k) is not None]  # fmt: skip
        if self.law == "brittle" and given:
            raise ValueError(
                f"{', '.join(given)} is for a softening law (bilinear, trilinear, exponential); "
                "the brittle law's s0 is material.critical_stretch"
            )
        if self.knee is not None and self.law != "trilinear":
            raise ValueError(f"knee is for law trilinear (got law {self.law!r})")
        if self.decay is not None and self.law != "exponential":
            raise ValueError(f"decay is for law exponential (got law {self.law!r})")
        if self.knee is not None:
            beta, gamma = self.knee
            if not (beta < 1.0 and gamma < 1.0 and beta + gamma <= 1.0):
                raise ValueError(
                    f"knee {list(self.knee)}: needs force fraction < 1, place < 1 and their sum "
                    "<= 1 (a convex softening branch)"
                )
        if (
            self.elastic_limit is not None
            and self.critical_stretch is not None
            and not (
                self.critical_stretch > self.elastic_limit
                or (self.law == "bilinear" and self.critical_stretch == self.elastic_limit)
            )
        ):
            raise ValueError(
                f"critical_stretch {self.critical_stretch} must exceed elastic_limit "
                f"{self.elastic_limit} (bilinear takes them equal: the brittle rule)"
            )
        return self

    @property
    def softening(self) -> bool:
        return self.law != "brittle"


class MaterialSpec(Strict):
    """What the mapping of every material holds; each material's schema class keeps it and
    adds its own keys (:class:`BondMaterial`, :class:`LpsMaterial`), registered under its
    ``model`` (:func:`register_material_schema`)."""

    #: the material's name in the registry (each schema class narrows it to its own)
    model: str
    youngs_modulus: PositiveFloat
    density: PositiveFloat
    partial_volume: Literal[PARTIAL_VOLUME_RULES] = "paper-current"  # type: ignore[valid-type]
    fracture_energy: PositiveFloat | None = None
    tensile_strength: PositiveFloat | None = None
    critical_stretch: CriticalStretch = CriticalStretch()
    damage: DamageSpec = DamageSpec()
    no_fail: list[str] = []

    #: why this material refuses a key of another material, by key (the message's tail)
    refuses: ClassVar[dict[str, str]] = {}

    @model_validator(mode="after")
    def _inputs_for_source(self):
        if self.damage.softening:
            return self._softening_inputs()
        src = self.critical_stretch.source
        if src in ("paper", "energy", "calibrated") and self.fracture_energy is None:
            raise ValueError(f"critical_stretch.source {src!r} needs material.fracture_energy")
        if src == "strength" and self.tensile_strength is None:
            raise ValueError("critical_stretch.source 'strength' needs material.tensile_strength")
        return self

    def _softening_inputs(self):
        d = self.damage
        if self.critical_stretch != CriticalStretch():
            raise ValueError(
                f"critical_stretch is the brittle law's s0; damage.law {d.law!r} takes "
                "tensile_strength and fracture_energy (or damage.elastic_limit and "
                "damage.critical_stretch)"
            )
        if d.elastic_limit is None and self.tensile_strength is None:
            raise ValueError(
                f"damage.law {d.law!r} needs material.tensile_strength (or damage.elastic_limit)"
            )
        if d.critical_stretch is None and self.fracture_energy is None:
            raise ValueError(
                f"damage.law {d.law!r} needs material.fracture_energy (or damage.critical_stretch)"
            )
        return self


class BondMaterial(MaterialSpec):
    """The paper's bond-based model (nu fixed by the dimension), ``model: bond``, the
    default."""

    model: Literal["bond"] = "bond"
    kernel: str = "quartic"
    # c0 from the continuum energy match (the paper), or scaled so the lattice's axial
    # modulus equals E (perifrac.material.calibration.lattice_calibration)
    calibration: Literal["continuum", "lattice"] = "continuum"
    # stiffen the bonds of particles near free surfaces and pre-crack faces so that each
    # stores the bulk's energy under uniaxial strains (perifrac.material.surface)
    surface_correction: Literal[SURFACE_CORRECTIONS] = "none"  # type: ignore[valid-type]
    # perifrac: a bond breaks once s >= s0 and adds no force from that step on (paper Eq. 6);
    # lammps: LAMMPS peri/pmb's rule, per-particle limits s0_i = s00 - alpha s with s00 the
    # critical stretch (perifrac.damage.lammps, docs/theory.md section 6); explicit solver
    # only
    breaking: Literal["perifrac", "lammps"] = "perifrac"
    # lammps only: alpha of s0_i = s00 - alpha s_min; None: 0.25, the value of LAMMPS's
    # examples/peri decks
    alpha: FiniteFloat | None = None

    refuses: ClassVar[dict[str, str]] = {
        "poissons_ratio": "bond-based fixes nu per dimension (1/3 plane stress, 1/4 plane "
        "strain and 3d)",
    }

    @field_validator("kernel")
    @classmethod
    def _known_kernel(cls, v: str) -> str:
        if v not in KERNEL_NAMES:
            raise ValueError(f"must be one of {sorted(KERNEL_NAMES)}")
        return v


class LpsMaterial(MaterialSpec):
    """The linear peridynamic solid (perifrac.material.lps), ``model: lps``: any nu in its
    range."""

    model: Literal["lps"]
    poissons_ratio: FiniteFloat
    # the influence function w(|xi|); None: constant (perifrac.material.lps.DEFAULT_INFLUENCE)
    influence: Literal["constant", "quartic"] | None = None
    # isotropic (None: the default) corrects w so the lattice's fourth moment is isotropic
    # (perifrac.material.lps.isotropy_coefficient); none keeps w
    influence_correction: Literal["isotropic", "none"] | None = None

    refuses: ClassVar[dict[str, str]] = {
        "calibration": "lps takes continuum only: the lattice calibration scales the "
        "bond-based c0, and LPS normalises by each particle's discrete weighted volume",
        "surface_correction": "lps takes none only: its weighted volume and dilatation use "
        "each particle's actual neighbourhood",
        "breaking": "lps takes perifrac only (LAMMPS's rule is PMB's)",
    }


#: ``material.model`` where a case leaves it out
DEFAULT_MODEL = "bond"
#: ``material.model`` -> its schema class; :func:`register_material_schema` adds one (a
#: material's factory registers both at once: :func:`perifrac.build.registry.register_material`)
MATERIAL_SCHEMAS: dict[str, type[MaterialSpec]] = {}


def register_material_schema(name: str, schema: type[MaterialSpec]) -> type[MaterialSpec]:
    """Make ``schema`` the keys of ``material.model: name`` and return it; its ``model``
    field must be ``Literal[name]``. Registering a name again with the same class does
    nothing; with another class it raises ``ValueError``."""
    if typing.get_args(schema.model_fields["model"].annotation) != (name,):
        raise ValueError(f"{schema.__name__}.model must be Literal[{name!r}]")
    known = MATERIAL_SCHEMAS.setdefault(name, schema)
    if known is not schema:
        raise ValueError(f"material.model {name!r} is {known.__name__} already")
    return schema


register_material_schema("bond", BondMaterial)
register_material_schema("lps", LpsMaterial)


def _material_error(key: str, value, message: str) -> ValidationError:
    """A validation error at ``material.<key>`` (the case's location is added above)."""
    error = PydanticCustomError("material_key", message)
    return ValidationError.from_exception_data(
        "Material", [InitErrorDetails(type=error, loc=(key,), input=value)]
    )


def _at_default(field, value) -> bool:
    """Whether ``value`` is the default of a schema's ``field`` (of the same type)."""
    default = field.get_default(call_default_factory=True)
    return type(value) is type(default) and value == default


def material_schema(value) -> type[MaterialSpec] | None:
    """The schema class of a raw material mapping's ``model`` (None where none is
    registered under it)."""
    name = value.get("model", DEFAULT_MODEL) if isinstance(value, dict) else None
    return MATERIAL_SCHEMAS.get(name) if isinstance(name, str) else None


def validate_material(value) -> MaterialSpec:
    """The ``material`` mapping validated by the schema its ``model`` names.

    A key of another registered material is dropped where it holds that material's default
    (so that a case changes its model with one ``--set material.model=...``: a bond-based
    example's ``kernel: quartic`` means nothing to LPS) and refused otherwise, naming the
    model it is for; a key of no material is left to the schema (an unknown key).
    """
    if isinstance(value, MaterialSpec):
        if MATERIAL_SCHEMAS.get(value.model) is type(value):
            return value
        value = value.model_dump()
    if not isinstance(value, dict):
        raise PydanticCustomError(
            "model_type", "must be a mapping of material keys (model, youngs_modulus, ...)"
        )
    schema = material_schema(value)
    if schema is None:
        names = ", ".join(sorted(MATERIAL_SCHEMAS))
        raise _material_error("model", value["model"], f"must be a registered model: {names}")
    keys = {}
    for key, given in value.items():
        owners = sorted(
            name
            for name, other in MATERIAL_SCHEMAS.items()
            if other is not schema and key in other.model_fields
        )
        if key in schema.model_fields or not owners:
            keys[key] = given
        elif not any(_at_default(MATERIAL_SCHEMAS[o].model_fields[key], given) for o in owners):
            why = schema.refuses.get(key)
            tail = f"; {why}" if why else ""
            raise _material_error(key, given, f"is for material.model: {', '.join(owners)}{tail}")
    return schema.model_validate(keys)


#: the case's ``material``: a tagged union keyed by ``model``, open to materials registered
#: at run time (:data:`MATERIAL_SCHEMAS`); dumps keep every key of the material's own class
Material = Annotated[SerializeAsAny[MaterialSpec], PlainValidator(validate_material)]


#: the material keys a block may not set, and why (docs/case-files.md#blocks)
BLOCK_REFUSED = {
    "model": "blocks are parts of one bond-based body",
    "density": "one mass density per body: the solvers' masses and time step take the scalar "
    "material.density",
    "poissons_ratio": "is for material.model: lps; blocks are bond-based",
    "influence": "is for material.model: lps; blocks are bond-based",
    "partial_volume": "one Eq. (21) rule per body (material.partial_volume)",
    "surface_correction": "one per body (material.surface_correction)",
    "no_fail": "a block is made no-fail by its own breakable: false",
}


class BlockMaterial(Strict):
    """The material keys a block overrides; those left out are the body's ``material``."""

    youngs_modulus: PositiveFloat | None = None
    kernel: str | None = None
    fracture_energy: PositiveFloat | None = None
    tensile_strength: PositiveFloat | None = None
    critical_stretch: CriticalStretch | None = None
    calibration: Literal["continuum", "lattice"] | None = None
    # keys of material that a block refuses (BLOCK_REFUSED says why)
    model: object = None
    density: object = None
    poissons_ratio: object = None
    influence: object = None
    partial_volume: object = None
    surface_correction: object = None
    no_fail: object = None

    @model_validator(mode="after")
    def _refused(self):
        for key, why in BLOCK_REFUSED.items():
            if getattr(self, key) is not None:
                raise ValueError(f"{key} cannot differ per block: {why}")
        return self

    def overrides(self) -> dict:
        """The keys given, as material keys."""
        return self.model_dump(exclude_none=True)


class BlockSpec(Strict):
    """A material block: the particles of the set ``set`` with the material keys of
    ``material`` overridden; ``breakable: false`` makes every bond that touches the block
    unbreakable (a no-fail zone, e.g. under grips)."""

    name: str
    set: str
    material: BlockMaterial = BlockMaterial()
    breakable: StrictBool = True


class InterfaceSpec(Strict):
    """The constants of the bonds between two blocks (perifrac.material.blocks): ``weaker``
    (the end whose bond breaks at the smaller force), ``mean`` (springs in series and the mean
    s0) or ``given`` (springs in series and the s0 of this mapping's own G0, ft or
    critical_stretch)."""

    rule: Literal["weaker", "mean", "given"] = "weaker"
    fracture_energy: PositiveFloat | None = None
    tensile_strength: PositiveFloat | None = None
    critical_stretch: CriticalStretch | None = None

    @model_validator(mode="after")
    def _own_constants(self):
        own = [k for k in ("fracture_energy", "tensile_strength", "critical_stretch")
               if getattr(self, k) is not None]  # fmt: skip
        if self.rule == "given" and not own:
            raise ValueError(
                "rule 'given' needs fracture_energy, tensile_strength or critical_stretch"
            )
        if self.rule != "given" and own:
            raise ValueError(f"{', '.join(own)} is for rule 'given' (got rule {self.rule!r})")
        return self


class Near(Strict):
    point: Vector
    radius: PositiveFloat


class Segment(Strict):
    """Particles within ``distance`` of the closed segment between two ``points``."""

    points: list[Vector]
    distance: PositiveFloat


#: a set's selectors, then its operations over lists of selectors
SET_SELECTORS = ("box", "boundary", "near", "fictitious", "region", "segment", "group")
SET_OPERATIONS = ("union", "intersection", "difference")


class SetSpec(Strict):
    """Exactly one selector (``box``, ``boundary`` (+ ``layers``), ``near``, ``fictitious``,
    ``region``, ``segment``, ``group``: a set a mesh or point file names) or one operation
    over a list of set specs (``difference``: the first minus the others)."""

    box: Box | None = None
    boundary: Side | None = None
    layers: Annotated[int, Field(ge=1, le=1000, strict=True)] = 1
    near: Near | None = None
    fictitious: Side | None = None
    region: RegionSpec | None = None
    segment: Segment | None = None
    group: Annotated[str, Field(min_length=1)] | None = None
    union: Annotated[list[SetSpec], Field(min_length=1)] | None = None
    intersection: Annotated[list[SetSpec], Field(min_length=1)] | None = None
    difference: Annotated[list[SetSpec], Field(min_length=2)] | None = None

    @model_validator(mode="after")
    def _one_selector(self):
        keys = SET_SELECTORS + SET_OPERATIONS
        given = [k for k in keys if getattr(self, k)]
        if len(given) != 1:
            raise ValueError(f"give exactly one of {', '.join(keys)} (got {given or 'none'})")
        return self

    def key(self) -> str:
        """The one selector or operation given."""
        return next(k for k in SET_SELECTORS + SET_OPERATIONS if getattr(self, k))


Scale = Literal["load_factor", "none"]


class DisplacementBC(Strict):
    type: Literal["displacement"]
    set: str
    ux: FiniteFloat | None = None
    uy: FiniteFloat | None = None
    uz: FiniteFloat | None = None
    scale: Scale = "load_factor"

    @model_validator(mode="after")
    def _some_component(self):
        if self.ux is None and self.uy is None and self.uz is None:
            raise ValueError("give at least one of ux, uy, uz")
        return self


class VelocityBC(Strict):
    """A prescribed velocity (m/s) of a set, times the load factor; a component left out is
    free. Explicit dynamics: u = u0 + v Lambda(t), Lambda the exact time integral of lambda
    (:mod:`perifrac.solvers.load_path`); quasi-static: a displacement rate over the
    pseudo-time of the loading (:attr:`perifrac.solvers.interface.Solver.pseudo_period`)."""

    type: Literal["velocity"]
    set: str
    vx: FiniteFloat | None = None
    vy: FiniteFloat | None = None
    vz: FiniteFloat | None = None

    @model_validator(mode="after")
    def _some_component(self):
        if self.vx is None and self.vy is None and self.vz is None:
            raise ValueError("give at least one of vx, vy, vz")
        return self


class ForceBC(Strict):
    """A total force (N), spread uniformly over a set as body force density."""

    type: Literal["force"]
    set: str
    total: Vector
    scale: Scale = "load_factor"


class TractionBC(Strict):
    """A traction (Pa) as the force density t / dx on a surface layer of particles: the
    outermost layer of a side (``boundary``), the part of it in a set (``boundary`` and
    ``set``), or a set taken as the layer (``set`` alone)."""

    type: Literal["traction"]
    boundary: Side | None = None
    set: str | None = None
    traction: Vector
    scale: Scale = "load_factor"

    @model_validator(mode="after")
    def _where(self):
        if self.boundary is None and self.set is None:
            raise ValueError("give boundary, set, or both (the part of a side in a set)")
        return self


BoundaryCondition = Annotated[
    DisplacementBC | VelocityBC | ForceBC | TractionBC, Field(discriminator="type")
]


class InitialVelocity(Strict):
    set: str = "all"
    velocity: Vector


class Probe(Strict):
    name: str
    point: Vector


class Plane(Strict):
    """A plane through ``point`` with normal ``normal`` (not zero)."""

    point: Vector
    normal: Vector


class DistanceGauge(Strict):
    """The change in distance between the particles nearest the two ``points`` (m)."""

    name: str
    type: Literal["distance"]
    points: list[Vector]


class ForceGauge(Strict):
    """The force (N) the rest of the body exerts through bonds on a ``set``, or that the side
    of a ``plane`` its normal points to exerts on the other side."""

    name: str
    type: Literal["force"]
    set: str | None = None
    plane: Plane | None = None

    @model_validator(mode="after")
    def _one_place(self):
        if (self.set is None) == (self.plane is None):
            raise ValueError("give exactly one of set or plane")
        return self


class CrackTipGauge(Strict):
    """How far the damage reaches from ``from`` along ``direction`` (m); without a
    ``direction``, the crack is followed: the largest distance from ``from`` of the cracked
    particles connected to it (perifrac.gauges)."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    name: str
    type: Literal["crack_tip"]
    direction: Vector | None = None
    start: Vector = Field(alias="from")
    # a particle counts as cracked above a third of its bonds broken, the crack-path threshold
    # of the damage maps (perifrac.output.overlay.CRACK_DAMAGE: the bonds across a straight
    # crack at m = 3)
    damage: Annotated[float, Field(gt=0.0, le=1.0, strict=True)] = 0.35


Gauge = Annotated[DistanceGauge | ForceGauge | CrackTipGauge, Field(discriminator="type")]


class Impactor(Strict):
    """A rigid indenter pushing particles out by the penalty force of LAMMPS ``fix indent``,
    force density K (R - r)^2 for a penetration R - r > 0 (:mod:`perifrac.contact`).

    ``shape``: ``sphere`` (3D) or ``circle`` (2D) about ``center``; ``cylinder`` (3D), the
    infinite cylinder through ``center`` along ``axis``; ``punch``, a flat face through
    ``center`` with outward ``normal`` (into the target) and half-width ``radius`` (a disc in
    3D, a segment in 2D). It moves at the prescribed ``velocity`` (m/s) times the load factor,
    or, with a ``mass`` (kg), freely from that initial velocity, pushed back by the contact
    force. ``stiffness``: K in N/m^5 (force density per squared metre of penetration); left
    out, the default of :func:`perifrac.contact.default_stiffness`."""

    name: str
    shape: Literal["sphere", "circle", "cylinder", "punch"]
    center: Vector
    radius: PositiveFloat
    axis: Literal["x", "y", "z"] | None = None
    normal: Vector | None = None
    velocity: Vector
    mass: PositiveFloat | None = None
    stiffness: PositiveFloat | None = None

    @model_validator(mode="after")
    def _shape_keys(self):
        if (self.shape == "cylinder") != (self.axis is not None):
            raise ValueError("axis is given for a cylinder, and only for a cylinder")
        if (self.shape == "punch") != (self.normal is not None):
            raise ValueError("normal is given for a punch, and only for a punch")
        return self


class Contact(Strict):
    """Silling's short-range force between particles without an intact bond (Silling and
    Askari 2005, Computers & Structures 83, the short-range forces; its form as in Peridigm's
    short-range force contact model), off by default.

    Two particles i, j nearer than d_ij = min(``spacing_factor`` |x_j - x_i|,
    ``radius_factor`` dx) in the current configuration repel with the force density
    (c_S / delta) (d_ij - |y_j - y_i|) V along the line between them, c_S = ``stiffness`` c0
    (:mod:`perifrac.contact`). Pairs with an intact bond are left to their bond unless
    ``bonded`` (then every pair feels it, as in LAMMPS ``peri/pmb`` and EMU). The pairs come
    from a k-d tree of the current positions, searched to d_max + ``skin`` dx and searched
    again once a particle has moved half the skin."""

    short_range: StrictBool = False
    bonded: StrictBool = False
    # Silling and Askari 2005: d_ij = min(0.9 |x_j - x_i|, 1.35 (r_i + r_j)), the
    # node radius r = dx / 2, so 1.35 (r_i + r_j) = 1.35 dx
    spacing_factor: PositiveFloat = 0.9
    radius_factor: PositiveFloat = 1.35
    # c_S = 15 c0: "15 is constant taken from the EMU Theory Manual, Silling, 12 May 2005,
    # p 18", as LAMMPS peri/pmb takes it (src/PERI/pair_peri_pmb.cpp)
    stiffness: PositiveFloat = 15.0
    skin: PositiveFloat = 0.5


class LoadFactor(Strict):
    """lambda(t) for explicit dynamics: a constant ``value``, or a ramp min(rate t, max)
    given by ``rate`` (1/s) or by ``duration`` (s, reaching 1 then holding); ``max`` left out
    (None) caps nothing; or a ``table`` of ``points`` [t, lambda], piecewise linear, constant
    before the first point and after the last. Quasi-static solvers take the table only, in
    pseudo-time (:class:`QuasiStatic`)."""

    type: Literal["constant", "ramp", "table"] = "constant"
    value: FiniteFloat = 1.0
    rate: PositiveFloat | None = None
    duration: PositiveFloat | None = None
    max: PositiveFloat | None = None
    points: list[list[FiniteFloat]] | None = None

    @model_validator(mode="after")
    def _ramp_rate(self):
        if self.type == "ramp" and (self.rate is None) == (self.duration is None):
            raise ValueError("a ramp needs exactly one of rate or duration")
        if self.type == "table":
            _check_table(self.points)
        return self

    def coefficients(self) -> tuple[float, float, float]:
        """(lam0, rate in 1/s, lam_max) of lambda(t) = min(lam0 + rate t, lam_max), for the
        types ``constant`` and ``ramp`` (a table is :class:`perifrac.solvers.load_path.Table`)."""
        if self.type == "table":
            raise ValueError("a load-factor table has no ramp coefficients")
        if self.type == "constant":
            return self.value, 0.0, math.inf
        top = math.inf if self.max is None else self.max
        if self.duration is not None:
            return 0.0, 1.0 / self.duration, min(1.0, top)
        return 0.0, self.rate, top


def _check_table(points: list[list[float]] | None) -> None:
    """A load-factor table: at least one point, each [t, lambda] with t >= 0 s, the times
    strictly increasing."""
    if not points:
        raise ValueError("a table needs points: a list of [t, lambda] pairs")
    for k, p in enumerate(points):
        if len(p) != 2:
            raise ValueError(f"points[{k}] must be one pair [t, lambda], got {p}")
        if p[0] < 0.0:
            raise ValueError(f"points[{k}]: the time t = {p[0]} must not be negative")
        if k and p[0] <= points[k - 1][0]:
            raise ValueError(
                f"points[{k}]: the times must increase strictly, got t = {p[0]} after "
                f"{points[k - 1][0]}"
            )


class TimeStep(Strict):
    dt: PositiveFloat | None = None
    safety: Annotated[float, Field(gt=0.0, le=1.0, strict=True)] = 0.8


class ExplicitSolver(TimeStep):
    type: Literal["explicit"]
    duration: PositiveFloat | None = None
    steps: Annotated[int, Field(ge=1, strict=True)] | None = None
    load_factor: LoadFactor = LoadFactor()

    @model_validator(mode="after")
    def _length(self):
        if (self.duration is None) == (self.steps is None):
            raise ValueError("give exactly one of solver.duration or solver.steps")
        return self


#: the most fine increments a critical-load search may take (a bound against runaway cases)
MAX_LOAD_INCREMENTS = 100_000
#: bounds on the solvers' iteration counts, so that no case file can ask for an endless loop
MAX_CHECK_INTERVAL = 1_000_000
MAX_STEP_BUDGET = 1_000_000_000


class LoadControl(Strict):
    """The critical-load search (paper section 4): load-factor increments ``coarse`` until the
    first bond breaks, then ``fine`` ones, until the structure fails or the next increment
    would pass ``max``.

    The failing coarse increment is taken back: the search resumes with fine increments from
    the last load that held, so the first damage is found at the fine resolution.
    """

    coarse: PositiveFloat
    fine: PositiveFloat
    max: PositiveFloat
    reference: PositiveFloat | None = None
    unit: str | None = None
    max_new_broken: Annotated[int, Field(ge=1, strict=True)] | None = None

    @model_validator(mode="after")
    def _order(self):
        if self.max / self.fine > MAX_LOAD_INCREMENTS:
            raise ValueError(
                f"load_control.max / load_control.fine must not exceed {MAX_LOAD_INCREMENTS}"
            )
        if self.fine > self.coarse:
            raise ValueError("load_control.fine must not exceed load_control.coarse")
        if self.coarse > self.max:
            raise ValueError("load_control.coarse must not exceed load_control.max")
        return self


#: the most gauge increments a path may take (as MAX_LOAD_INCREMENTS bounds the search's)
MAX_GAUGE_INCREMENTS = MAX_LOAD_INCREMENTS
#: ``solver.control.type`` of the static solver: path following on a gauge, the critical-load
#: search, step loading of a displacement drive (:meth:`StaticSolver._control_types`)
CONTROL_TYPES = ("gauge", "load", "displacement")
#: halvings of ``control.increment`` a step may take before the path stops
GAUGE_HALVINGS = 10


class GaugeControl(Strict):
    """Path following under gauge control (indirect displacement control, an arc-length
    method constrained on a gauge): the load factor is an unknown, and the ``distance``
    gauge named ``gauge`` grows by ``increment`` (m) each step, halved where a step does not
    converge (at most :data:`GAUGE_HALVINGS` times) and grown back as steps converge again,
    until it reaches ``max`` or, past the peak, the load falls below ``load_fraction`` of it.
    """

    type: Literal["gauge"]
    gauge: str
    increment: PositiveFloat
    max: PositiveFloat
    load_fraction: Annotated[float, Field(gt=0.0, lt=1.0, strict=True)] | None = None
    softening_increment: Annotated[float, Field(gt=0.0, le=1.0, strict=True)] = 0.1

    @model_validator(mode="after")
    def _order(self):
        if self.increment > self.max:
            raise ValueError("control.increment must not exceed control.max")
        if self.max / self.increment > MAX_GAUGE_INCREMENTS:
            raise ValueError(
                f"control.max / control.increment must not exceed {MAX_GAUGE_INCREMENTS}"
            )
        return self


class PostFailure(Strict):
    """Explicit dynamics after the failing increment (paper Fig. 11 b-d, 13 b-d)."""

    duration: PositiveFloat
    snapshots: list[PositiveFloat] = []


class QuasiStatic(TimeStep):
    """What every quasi-static solver shares: the Eq. (19) tolerance and the loading.

    Step loading goes lambda = 0 -> 1 in ``increments`` equal increments (Eq. 16), or follows
    ``load_factor``, a table of [t, lambda] in pseudo-time (up, down, cycles), at
    ``increments`` equal steps of t from 0 to its last point.
    """

    beta: PositiveFloat = 5.0e-7  # paper section 4, Eq. (19)
    increments: Annotated[int, Field(ge=1, le=100000, strict=True)] = 1
    load_factor: LoadFactor | None = None
    load_control: LoadControl | None = None
    post_failure: PostFailure | None = None

    @model_validator(mode="after")
    def _post_failure_needs_search(self):
        if self.post_failure is not None and self.load_control is None:
            raise ValueError("post_failure needs load_control (it starts at the failing load)")
        return self

    @model_validator(mode="after")
    def _load_table(self):
        lf = self.load_factor
        if lf is None:
            return self
        if lf.type != "table":
            raise ValueError(
                f"load_factor.type: a quasi-static solver takes only a table "
                f"({{type: table, points: [[t, lambda], ...]}}), got {lf.type!r}"
            )
        if self.load_control is not None:
            raise ValueError(
                "load_factor (a table) and load_control exclude each other: the search "
                "chooses its own loads"
            )
        if lf.points[0][1] != 0.0:
            raise ValueError(
                f"load_factor.points[0]: the loading starts from the unloaded body, so "
                f"lambda must be 0 there, got {lf.points[0][1]}"
            )
        return self


class DampedSolver(QuasiStatic):
    """The paper's local damping (Eq. 15, 25) with step loading (Eq. 16-19)."""

    type: Literal["damped"]
    damping: PositiveFloat = 1.0e6  # paper section 4: C = 1e6 kg/(m^3 s)
    increment_check: Literal["split", "refuse"] = "split"
    check_interval: Annotated[int, Field(ge=1, le=MAX_CHECK_INTERVAL, strict=True)] = 200
    max_steps_per_increment: Annotated[int, Field(ge=1, le=MAX_STEP_BUDGET, strict=True)] = (
        2_000_000
    )


class AdrSolver(QuasiStatic):
    """Adaptive dynamic relaxation (Kilic and Madenci 2010)."""

    type: Literal["adr"]
    check_interval: Annotated[int, Field(ge=1, le=MAX_CHECK_INTERVAL, strict=True)] = 100
    max_steps_per_increment: Annotated[int, Field(ge=1, le=MAX_STEP_BUDGET, strict=True)] = (
        2_000_000
    )


class StaticSolver(QuasiStatic):
    """Implicit static solve of the linearised bond stiffness, with Newton-type corrections on
    the residual of the force kernel."""

    type: Literal["static"]
    linear_solver: Literal[
        "auto", "pardiso", "cholmod", "splu", "amg-cg", "petsc", "petsc-mumps"
    ] = "auto"
    #: how the LPS tangent enters the Newton-type corrections (material.model: lps only):
    #: ``assembled``, the exact tangent factored by ``linear_solver``; ``newton-krylov``, its
    #: matrix-free product in CG preconditioned by the factor of a bond-based majorant; left
    #: out: the static solver's default (:data:`perifrac.solvers.static.DEFAULT_LPS_TANGENT`)
    lps_tangent: Literal["assembled", "newton-krylov"] | None = None
    max_iterations: Annotated[int, Field(ge=1, le=10_000, strict=True)] = 50
    max_breaking_solves: Annotated[int, Field(ge=1, le=1_000_000, strict=True)] = 200
    #: path following on a gauge (softening bonds); left out: step loading or the search.
    #: ``{type: load, ...}`` and ``{type: displacement, ...}`` spell those two here
    #: (:meth:`_control_types`)
    control: GaugeControl | None = None
    #: how a path's steps (``control: {type: gauge}``) reach equilibrium with softening bonds:
    #: ``condensed``, Newton on the process zone's unknowns by the elastic factor's columns
    #: (:mod:`perifrac.solvers.condensed`; where the case suits it: one process, a direct
    #: solver, no contact, a lattice body, supports that hold every rigid motion), else
    #: ``full``, Newton on every unknown
    path_iteration: Literal["condensed", "events", "full"] = "condensed"

    @model_validator(mode="before")
    @classmethod
    def _control_types(cls, data):
        """``control: {type: load, coarse, fine, max, ...}`` is the critical-load search
        (``load_control``'s keys), ``control: {type: displacement, increments, load_factor}``
        step loading of the case's drive (``increments``, ``load_factor``): the same
        loadings, put under the keys where they live (one spelling of each at a time)."""
        control = data.get("control") if isinstance(data, dict) else None
        kind = control.get("type") if isinstance(control, dict) else None
        if kind not in CONTROL_TYPES[1:]:
            if isinstance(control, dict) and kind != CONTROL_TYPES[0]:
                raise ValueError(
                    f"control.type: got {kind!r}; allowed: {', '.join(CONTROL_TYPES)}"
                )
            return data
        data = {k: v for k, v in data.items() if k != "control"}
        rest = {k: v for k, v in control.items() if k != "type"}
        moved = {"load_control": rest} if kind == "load" else rest
        for key in moved:
            if kind == "displacement" and key not in ("increments", "load_factor"):
                raise ValueError(
                    f"control.{key}: control of type displacement takes increments and load_factor"
                )
            if key in data:
                raise ValueError(
                    f"control (type {kind}) and {key} give the same loading twice; keep one"
                )
        return data | moved

    @model_validator(mode="after")
    def _one_loading(self):
        if self.control is not None and (
            self.load_control is not None or self.load_factor is not None
        ):
            raise ValueError(
                "control (path following) excludes load_control and load_factor: the path "
                "chooses its own loads"
            )
        return self


Solver = Annotated[
    ExplicitSolver | DampedSolver | AdrSolver | StaticSolver, Field(discriminator="type")
]


class LoadCurve(Strict):
    """The two ``history.csv`` columns ``load_curve.png`` plots, y against x; a scalar gauge
    may be named by its name."""

    x: str
    y: str


class ReferenceCurve(Strict):
    """A measured or computed curve that ``load_curve.png`` draws beside the run's: a CSV file
    of two columns (x, y; lines starting with ``#`` and a header line of names skipped), read
    relative to the case file, each column times its scale into the plot's SI units (m, N)."""

    file: str
    label: str = "reference"
    x_scale: PositiveFloat = 1.0
    y_scale: PositiveFloat = 1.0


class FrameRule(Strict):
    """VTK frames beside the ``output.vtk_frames`` a run spreads over its course:
    ``each_load``, a frame at every load a quasi-static run holds (each accepted load of a
    critical-load search, each increment of step loading, each step of path following);
    ``broken_bonds``, a frame whenever this many more bonds have broken since the last frame
    (checked at each history row). One of them or both."""

    each_load: StrictBool = False
    broken_bonds: Annotated[int, Field(ge=1, strict=True)] | None = None

    @model_validator(mode="after")
    def _some(self):
        if not self.each_load and self.broken_bonds is None:
            raise ValueError("give each_load: true, broken_bonds: N (a bond count), or both")
        return self


#: a zoom window of damage.png: two opposite corners [[x0, y0], [x1, y1]], m
ZoomWindow = Annotated[list[Annotated[Vector, Field(min_length=2, max_length=2)]],
                       Field(min_length=2, max_length=2)]  # fmt: skip


class Output(Strict):
    history_every: Annotated[int, Field(ge=1, strict=True)] | None = None
    vtk: StrictBool = True
    vtk_frames: Annotated[int, Field(ge=1, le=10000, strict=True)] = 10
    #: frames at each held load and every N broken bonds (FrameRule); None: vtk_frames alone
    frames: FrameRule | None = None
    plots: StrictBool = True
    #: crack_path.csv and crack_path.vtu at the end of the run (perifrac.output.crack_path)
    crack_path: StrictBool = True
    #: windows of damage.png drawn as damage_zoom1.png, ...: one [[x0, y0], [x1, y1]] (m, the
    #: xy view; a 3D body's mid-plane normal to z) or a list of them
    zoom: list[ZoomWindow] | None = None
    #: magnification of the deformed view in ``displacement.png``: a positive number, or
    #: "auto" (the largest displacement drawn at a tenth of the body's size)
    deformation_scale: PositiveFloat | Literal["auto"] = "auto"
    #: the columns load_curve.png plots; None: the load-displacement pair the case names
    load_curve: LoadCurve | None = None
    #: the history column (or scalar gauge) whose largest value is summary.json's
    #: peak_force, a leading - negating it; None: drive_force, the drive's own force
    peak_force: str | None = None
    #: a curve drawn beside the run's in load_curve.png (an experiment's, a reference model's)
    reference_curve: ReferenceCurve | None = None

    @field_validator("zoom", mode="before")
    @classmethod
    def _one_window(cls, v):
        """One window [[x0, y0], [x1, y1]] stands for a list of one."""
        if isinstance(v, list) and v and isinstance(v[0], list) and v[0]:
            if not isinstance(v[0][0], list):
                return [v]
        return v

    @field_validator("zoom")
    @classmethod
    def _ordered(cls, v):
        for k, ((x0, y0), (x1, y1)) in enumerate(v or []):
            if not (x0 < x1 and y0 < y1):
                raise ValueError(
                    f"window {k + 1}: [[x0, y0], [x1, y1]] needs x0 < x1 and y0 < y1 (the lower "
                    "left and the upper right corner)"
                )
        return v


class RunOptions(Strict):
    """How a run looks after itself. ``checkpoint_every``: a number of steps (an integer), or
    wall-clock seconds written as a string ending in ``s`` (``"120s"``)."""

    checkpoint_every: Annotated[int, Field(ge=1, strict=True)] | str | None = None

    @field_validator("checkpoint_every")
    @classmethod
    def _every(cls, v):
        if isinstance(v, str):
            import re

            if not re.fullmatch(r"\d+(\.\d+)?s", v) or float(v[:-1]) <= 0:
                raise ValueError("must be a step count or seconds like '120s'")
        return v

    def due(self, steps_since: int, seconds_since: float) -> bool:
        v = self.checkpoint_every
        if v is None:
            return False
        if isinstance(v, str):
            return seconds_since >= float(v[:-1])
        return steps_since >= v


class Compare(Strict):
    """A probe reading to print beside a closed form of :mod:`perifrac.reference.closed_forms`."""

    probe: str
    component: Literal["ux", "uy", "uz"]
    closed_form: Literal["timoshenko_cantilever"]


class Parallel(Strict):
    """How ``mpiexec -n P`` splits the body (ignored in a serial run; docs/parallel.md).
    ``decomposition``: recursive coordinate bisection; ``balance``: the work each cut
    balances, bond entries (the force loop's work) or particles."""

    decomposition: Literal["rcb"] = "rcb"
    balance: Literal["bonds", "particles"] = "bonds"


#: a case name: the run directory is runs/<name>, so a plain file name of letters, digits,
#: '.', '_' and '-' (no '/', no '..', no hidden name), at most 100 characters (well below the
#: 255 bytes of a file name on Linux and macOS file systems)
CASE_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9._-]{0,99}")


class Case(Strict):
    name: str = "case"
    dimension: Literal["plane_stress", "plane_strain", "3d"] = "plane_stress"
    geometry: Geometry
    discretization: Discretization
    material: Material
    sets: dict[str, SetSpec] = {}
    blocks: list[BlockSpec] = []
    interface: InterfaceSpec = InterfaceSpec()
    boundary_conditions: list[BoundaryCondition] = []
    initial_conditions: list[InitialVelocity] = []
    probes: list[Probe] = []
    gauges: list[Gauge] = []
    impactors: list[Impactor] = []
    contact: Contact = Contact()
    compare: list[Compare] = []
    solver: Solver
    output: Output = Output()
    run: RunOptions = RunOptions()
    parallel: Parallel = Parallel()

    @field_validator("name")
    @classmethod
    def _plain_name(cls, v: str) -> str:
        if CASE_NAME.fullmatch(v) is None:
            raise ValueError(
                "must be a plain file name (the run directory is runs/<name>): 1 to 100 "
                "letters, digits, '.', '_' or '-', not starting with '.' or '-'"
            )
        return v

    @property
    def dim(self) -> int:
        return 3 if self.dimension == "3d" else 2
