"""The parameters of a one-joint drive line and their rules.

Every input of the model: the study's input form plus the fields it lacked (REFERENCE.md §1,
§2). Parameter records are frozen and hashable (usable as cache and task keys). Every rule
fails with one line ``<field>: <allowed>, got <value>`` naming the field by its place in a
case file (``geometry.yoke_width``).
"""
from __future__ import annotations

import warnings
from collections.abc import Iterator
from dataclasses import dataclass, field, fields, replace

from ujfe.errors import InputError
from ujfe.fe.mesh import SUPPORT_KINDS
from ujfe.fe.sections import Material
from ujfe.validate import integer, number

COMPONENTS = ("input_shaft", "input_yoke", "cross_pin", "output_yoke", "output_shaft")
STEEL = Material(E=2.0e11, density=7850.0, poisson=0.3)   # the study's Table 4.1

GEOMETRY_FIELDS = ("input_shaft_length", "output_shaft_length", "cross_pin_length", "yoke_offset",
                   "input_shaft_diameter", "output_shaft_diameter", "cross_pin_diameter",
                   "yoke_width", "yoke_height")
BORE_FIELDS = {"input_shaft_bore": "input_shaft_diameter",
               "output_shaft_bore": "output_shaft_diameter"}
MESH_FIELDS = {"input_shaft": "input_shaft_elements", "output_shaft": "output_shaft_elements",
               "yoke_branch": "yoke_branch_elements", "cross_pin": "cross_pin_elements"}
MATERIAL_FIELDS = ("E", "density", "poisson")
PRACTICAL_ALPHA_DEG = 40.0
MAX_DOFS = 500_000     # 6 per node; the 100,312-DOF benchmark model took 370 MB

# Documented ranges (docs/cases.md), closed intervals. Why bounds at all: each field is valid
# alone far outside them, but 1e300 m overflows the element matrices to NaN and a 1e6 m yoke
# or 1e-300 Pa leaves elastic modes below the eigen-solver's resolution (reported as 0 Hz);
# the bounds span drive lines from a 1 mm model to a 100 m ship shaft with margin.
RANGES = {
    "input_shaft_length": (1e-3, 100.0), "output_shaft_length": (1e-3, 100.0),
    "cross_pin_length": (1e-3, 10.0), "yoke_offset": (1e-3, 10.0),
    "input_shaft_diameter": (1e-4, 10.0), "output_shaft_diameter": (1e-4, 10.0),
    "cross_pin_diameter": (1e-4, 10.0), "yoke_width": (1e-4, 10.0), "yoke_height": (1e-4, 10.0),
}
E_RANGE = (1e6, 1e13)              # Pa: soft polymers to above diamond
DENSITY_RANGE = (1.0, 1e5)         # kg/m^3
BEARING_MAX = 1e13                 # N/m and N m/rad, per spring
PSI_LIMIT = 1e6                    # |psi_deg| [deg]: beyond, sin and cos lose 1e-12
MAX_ELEMENTS = 100_000             # per element-count field (MAX_DOFS bounds the sum)


@dataclass(frozen=True)
class Materials:
    """One Material per component; reads like the mapping component -> Material."""
    input_shaft: Material = STEEL
    input_yoke: Material = STEEL
    cross_pin: Material = STEEL
    output_yoke: Material = STEEL
    output_shaft: Material = STEEL

    def __getitem__(self, component: str) -> Material:
        if component not in COMPONENTS:
            raise KeyError(component)
        return getattr(self, component)

    def keys(self) -> tuple[str, ...]:
        return COMPONENTS

    def __iter__(self) -> Iterator[str]:
        return iter(COMPONENTS)

    def __len__(self) -> int:
        return len(COMPONENTS)

    def items(self) -> Iterator[tuple[str, Material]]:
        return ((c, getattr(self, c)) for c in COMPONENTS)


@dataclass(frozen=True)
class JointParameters:
    """Every input of the model (the study's input form plus the fields it lacked).

    Lengths and diameters in m; ``cross_pin_length`` tip to tip; ``yoke_offset`` from each
    shaft end to the cross-pin centre; the yoke section is ``yoke_width`` normal to the plane
    of its yoke by ``yoke_height`` in that plane; ``*_bore`` inner diameters of hollow shafts
    (0: solid). ``materials`` gives each of ``COMPONENTS`` its Material (a ``Materials``, or a
    dict of all five). Element counts: per shaft, per yoke branch, per pin (even: each pin is
    split at the centre). Supports of the input shaft's far end and the output shaft's free
    end: one of ``SUPPORT_KINDS``; ``bearing_stiffness`` (kx, ky, kz, krx, kry, krz) [N/m,
    N m/rad] in global axes for ``elastic``. ``alpha_deg`` shaft inclination, ``psi_deg``
    input angle [deg].
    """
    input_shaft_length: float = 1.0
    output_shaft_length: float = 1.0
    cross_pin_length: float = 0.05
    yoke_offset: float = 0.025
    input_shaft_diameter: float = 0.010
    output_shaft_diameter: float = 0.010
    input_shaft_bore: float = 0.0
    output_shaft_bore: float = 0.0
    cross_pin_diameter: float = 0.005
    yoke_width: float = 0.010
    yoke_height: float = 0.010
    materials: Materials = field(default_factory=Materials)
    input_shaft_elements: int = 5
    output_shaft_elements: int = 5
    yoke_branch_elements: int = 5
    cross_pin_elements: int = 4
    input_end: str = "clamped"
    output_end: str = "free"
    bearing_stiffness: tuple = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    alpha_deg: float = 0.0
    psi_deg: float = 0.0

    def __post_init__(self) -> None:
        validate_parameters(self)
        # hashable from here on: the checked dict and sequence as their frozen forms
        if not isinstance(self.materials, Materials):
            object.__setattr__(self, "materials", Materials(**self.materials))
        object.__setattr__(self, "bearing_stiffness", tuple(self.bearing_stiffness))

    def angles(self) -> dict:
        """The joint's angles [deg] for reports: ``alpha_deg``, ``psi_deg``."""
        return {"alpha_deg": self.alpha_deg, "psi_deg": self.psi_deg}

    def refined(self, factor: int) -> "JointParameters":
        """The same joint with every element count multiplied by ``factor``."""
        return replace(self,
                       input_shaft_elements=self.input_shaft_elements * factor,
                       output_shaft_elements=self.output_shaft_elements * factor,
                       yoke_branch_elements=self.yoke_branch_elements * factor,
                       cross_pin_elements=self.cross_pin_elements * factor)


PARAMETER_NAMES = tuple(f.name for f in fields(JointParameters))


def _check_materials(materials: object) -> None:
    if isinstance(materials, Materials):
        return
    if not isinstance(materials, dict) or set(materials) != set(COMPONENTS):
        raise InputError(f"material: one Material for each of {', '.join(COMPONENTS)}, "
                         f"got {sorted(materials) if isinstance(materials, dict) else materials!r}")
    for component, material in materials.items():
        if not isinstance(material, Material):
            raise InputError(f"material.{component}: a Material(E, density, poisson), "
                             f"got {material!r}")


def check_material(where: str, material: Material) -> None:
    """The documented ranges of E [Pa], density [kg/m^3] and poisson; InputError naming
    ``where.E`` etc. (``where`` as in a case file: ``material`` or ``material.cross_pin``)."""
    number(f"{where}.E", material.E, low=E_RANGE[0], low_open=False, high=E_RANGE[1],
           high_open=False, what=" [Pa]")
    number(f"{where}.density", material.density, low=DENSITY_RANGE[0], low_open=False,
           high=DENSITY_RANGE[1], high_open=False, what=" [kg/m^3]")
    number(f"{where}.poisson", material.poisson, low_open=False, high=0.5)


def check_supports(p: object) -> None:
    """``p.input_end``, ``p.output_end`` (``SUPPORT_KINDS``) and ``p.bearing_stiffness`` (six
    springs in [0, ``BEARING_MAX``], one > 0 for an elastic support) of a one-joint case or a
    drive line; InputError naming ``supports.<field>``."""
    for end in ("input_end", "output_end"):
        if getattr(p, end) not in SUPPORT_KINDS:
            raise InputError(f"supports.{end}: one of {', '.join(SUPPORT_KINDS)}, "
                             f"got {getattr(p, end)!r}")
    stiffness = p.bearing_stiffness
    if isinstance(stiffness, (str, bytes)) or not hasattr(stiffness, "__len__") or len(stiffness) != 6:
        raise InputError(f"supports.bearing_stiffness: six numbers >= 0 (kx ky kz [N/m], "
                         f"krx kry krz [N m/rad]), got {stiffness!r}")
    for k in stiffness:
        number("supports.bearing_stiffness", k, low_open=False, high=BEARING_MAX, high_open=False,
               what=" (kx ky kz [N/m], krx kry krz [N m/rad])")
    if "elastic" in (p.input_end, p.output_end) and not any(k > 0 for k in stiffness):
        raise InputError(f"supports.bearing_stiffness: at least one positive spring for an "
                         f"elastic support, got {list(stiffness)!r}")


def validate_parameters(p: JointParameters) -> None:
    """Check a ``JointParameters``; raises InputError on the first bad field."""
    for name in GEOMETRY_FIELDS:
        low, high = RANGES[name]
        number(f"geometry.{name}", getattr(p, name), low=low, low_open=False, high=high,
               high_open=False, what=" [m]")
    for bore, diameter in BORE_FIELDS.items():
        number(f"geometry.{bore}", getattr(p, bore), low_open=False,
               high=getattr(p, diameter), what=f" [m], below geometry.{diameter}")
    _check_materials(p.materials)
    for component, material in p.materials.items():
        check_material(f"material.{component}", material)
    counts = {key: integer(f"mesh.{key}", getattr(p, name), minimum=2 if key == "cross_pin" else 1,
                           even=key == "cross_pin", maximum=MAX_ELEMENTS)
              for key, name in MESH_FIELDS.items()}
    # the study's node count: shafts, four yoke branches, two pins and the three shared nodes
    dofs = 6 * (counts["input_shaft"] + counts["output_shaft"] + 4 * counts["yoke_branch"]
                + 2 * counts["cross_pin"] + 3)
    if dofs > MAX_DOFS:
        raise InputError(f"mesh: at most {MAX_DOFS} DOF (6 per node) in all, got {dofs} from "
                         f"{', '.join(f'{k} = {v}' for k, v in counts.items())}")
    check_supports(p)
    number("joint.alpha_deg", p.alpha_deg, low_open=False, high=90.0, what=" [deg]")
    number("joint.psi_deg", p.psi_deg, low=-PSI_LIMIT, low_open=False, high=PSI_LIMIT,
           high_open=False, what=" [deg]")
    if p.alpha_deg > PRACTICAL_ALPHA_DEG:
        warnings.warn(f"joint.alpha_deg = {p.alpha_deg:g} exceeds {PRACTICAL_ALPHA_DEG:g} deg, "
                      f"the study's practical limit for a Cardan joint", stacklevel=3)
    shaft = max(p.input_shaft_diameter, p.output_shaft_diameter)
    if p.cross_pin_length <= shaft:
        raise InputError(f"geometry.cross_pin_length: must exceed the shaft diameters "
                         f"({shaft:g} m) so the yoke tips clear the shaft, got {p.cross_pin_length!r}")
    if p.yoke_offset <= 0.5 * p.cross_pin_diameter:
        raise InputError(f"geometry.yoke_offset: must exceed half the cross-pin diameter "
                         f"({0.5 * p.cross_pin_diameter:g} m) so the shaft ends clear the cross, "
                         f"got {p.yoke_offset!r}")
