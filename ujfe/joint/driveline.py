"""Drive lines of two or more Cardan joints: parameters, rules, geometry and segments.

A drive line is shaft 0 (the input) — joint 1 — shaft 1 — … — joint N — shaft N (the output),
every joint built by the same ``JointSegment`` mesh code as the one-joint line, every shaft a
``ShaftSegment`` (``ujfe.joint.builder``).

Frames and angles (global frame of REFERENCE.md §2, SI, angles of the case file in degrees):
shaft 0 lies along X, joint 1's cross centre at the origin. Each shaft k carries a frame F_k
(its x axis the shaft axis); F_0 = I. Joint i turns the bend plane about the incoming axis by
its *bend-plane angle* γ_i, L_i = F_{i−1} R_x(γ_i) (γ_1 from the global XZ plane, γ_i from
joint i−1's bend plane), then bends by β_i towards L_i's z axis: output axis
b_i = L_i (cos β_i, 0, sin β_i), F_i = L_i R_y(−β_i). So γ_2 = 180° bends back (the Z line,
input and output parallel) and γ_2 = 0 bends on (the W line); 0 < γ_2 < 180° is a 3D line.
The *yoke phase* δ_1 of joint 1 is its input yoke's angle from its bend plane (the one-joint
line's ψ: pin 1 = L_1 (0, −sin δ_1, cos δ_1)); δ_i of joint i ≥ 2 is the angle of its input
yoke from joint i−1's output yoke about shaft i−1 (pin 1 of joint i is pin 2 of joint i−1
turned by δ_i about b_{i−1}; 0: the intermediate shaft's yokes in phase). Pin 2 is normal to
pin 1 and to the output axis, as the Cardan kinematics prescribes. The mesh is built in this
reference configuration (chain input angle φ = 0).

The kinematics of the line is ``ujfe.joint.kinematics.chain_output_angle`` with the phases of
``chain_phases``: constant velocity for two joints exactly when β_1 = β_2 and δ_2 = γ_2
(mod 180°), the Z and W lines with yokes in phase among them.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ujfe.errors import InputError
from ujfe.fe.mesh import Mesh
from ujfe.fe.sections import Material, hollow_circle, rectangle
from ujfe.joint.builder import JointSegment, ShaftSegment, compose
from ujfe.joint.parameters import MAX_DOFS, STEEL, check_material, check_supports
from ujfe.validate import integer, number


@dataclass(frozen=True)
class DriveJoint:
    """One Cardan joint of a drive line: ``bend_deg`` β in [0, 90), ``plane_deg`` γ and
    ``phase_deg`` δ [deg] (module doc); its dimensions [m] as in the one-joint case
    (``cross_pin_length`` tip to tip, ``yoke_offset`` from the centre to each yoke's root,
    yoke ``yoke_width`` normal to its plane by ``yoke_height``); element counts per yoke
    branch and per pin (even)."""
    bend_deg: float = 0.0
    plane_deg: float = 0.0
    phase_deg: float = 0.0
    cross_pin_length: float = 0.05
    yoke_offset: float = 0.025
    cross_pin_diameter: float = 0.005
    yoke_width: float = 0.010
    yoke_height: float = 0.010
    yoke_branch_elements: int = 5
    cross_pin_elements: int = 4


@dataclass(frozen=True)
class DriveShaft:
    """One shaft of a drive line: ``length`` between the yoke roots, ``diameter`` and ``bore``
    (0: solid) [m], ``elements`` along it."""
    length: float = 1.0
    diameter: float = 0.010
    bore: float = 0.0
    elements: int = 5


JOINT_FIELDS = tuple(DriveJoint.__dataclass_fields__)
SHAFT_FIELDS = tuple(DriveShaft.__dataclass_fields__)


@dataclass(frozen=True)
class DriveLineParameters:
    """A drive line of N = len(joints) >= 2 Cardan joints and N + 1 shafts (input first), one
    ``material`` for every part, supports of the input's far end and the output's free end
    (``SUPPORT_KINDS``; ``bearing_stiffness`` (kx, ky, kz, krx, kry, krz) [N/m, N m/rad],
    global axes, for ``elastic``). Frozen and hashable; validated on construction."""
    joints: tuple = (DriveJoint(), DriveJoint())
    shafts: tuple = (DriveShaft(), DriveShaft(), DriveShaft())
    material: Material = STEEL
    input_end: str = "clamped"
    output_end: str = "free"
    bearing_stiffness: tuple = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    materials: dict = field(init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        for name in ("joints", "shafts", "bearing_stiffness"):
            value = getattr(self, name)
            if isinstance(value, (list, tuple)):
                object.__setattr__(self, name, tuple(value))
        validate_driveline(self)
        # the part -> Material map the exports read, as for the one-joint line
        parts = [f"shaft{k}" for k in range(len(self.shafts))] + [
            f"joint{i}.{part}" for i in range(1, len(self.joints) + 1)
            for part in ("input_yoke", "cross_pin", "output_yoke")]
        object.__setattr__(self, "materials", {part: self.material for part in parts})

    def refined(self, factor: int) -> "DriveLineParameters":
        """The same line with every element count multiplied by ``factor``."""
        return replace(
            self,
            joints=tuple(replace(j, yoke_branch_elements=j.yoke_branch_elements * factor,
                                 cross_pin_elements=j.cross_pin_elements * factor)
                         for j in self.joints),
            shafts=tuple(replace(s, elements=s.elements * factor) for s in self.shafts))

    def angles(self) -> dict:
        """The joints' angles [deg] for reports: bend, bend plane and yoke phase per joint."""
        return {"joints": [{"bend_deg": j.bend_deg, "plane_deg": j.plane_deg,
                            "phase_deg": j.phase_deg} for j in self.joints]}

    @property
    def bends(self) -> tuple[float, ...]:
        """β_i [rad]."""
        return tuple(math.radians(j.bend_deg) for j in self.joints)

    @property
    def phases(self) -> tuple[float, ...]:
        """The chain phases of ``chain_phases`` [rad] for ``ujfe.joint.kinematics``."""
        return chain_phases([math.radians(math.fmod(j.phase_deg, 360.0)) for j in self.joints],
                            [math.radians(math.fmod(j.plane_deg, 360.0)) for j in self.joints])


PARAMETER_NAMES = ("joints", "shafts", "material", "input_end", "output_end", "bearing_stiffness")


def chain_phases(yoke_phases: Sequence[float], planes: Sequence[float]) -> tuple[float, ...]:
    """Phases c_i [rad] of the chain relation (``ujfe.joint.kinematics.chain_output_angle``):
    joint i's local input angle (from its bend plane) is ψ_i = θ_{i−1} + c_i, θ_{i−1} the
    angle of shaft i−1 as the relation carries it. From the yoke phases δ_i and bend-plane
    angles γ_i [rad]: c_1 = δ_1 and c_i = c_{i−1} + δ_i − γ_i − π/2, since pin 2 of joint i−1
    lies a quarter turn from its output angle's zero and pin 1 of joint i is that pin turned
    by δ_i, read from a bend plane turned by γ_i (module doc)."""
    phases = [yoke_phases[0]]
    for delta, gamma in zip(yoke_phases[1:], planes[1:]):
        phases.append(phases[-1] + delta - gamma - 0.5 * math.pi)
    return tuple(phases)


def _check_joint(where: str, j: object, shafts: tuple) -> None:
    if not isinstance(j, DriveJoint):
        raise InputError(f"{where}: a table of {', '.join(JOINT_FIELDS)}, got {j!r}")
    number(f"{where}.bend_deg", j.bend_deg, low_open=False, high=90.0, what=" [deg]")
    for name in ("plane_deg", "phase_deg"):
        number(f"{where}.{name}", getattr(j, name), low=-math.inf, what=" [deg]")
    for name in ("cross_pin_length", "yoke_offset", "cross_pin_diameter", "yoke_width",
                 "yoke_height"):
        number(f"{where}.{name}", getattr(j, name), what=" [m]")
    integer(f"{where}.yoke_branch_elements", j.yoke_branch_elements)
    integer(f"{where}.cross_pin_elements", j.cross_pin_elements, minimum=2, even=True)
    shaft = max(s.diameter for s in shafts)
    if j.cross_pin_length <= shaft:
        raise InputError(f"{where}.cross_pin_length: must exceed the diameters of the shafts "
                         f"it joins ({shaft:g} m), got {j.cross_pin_length!r}")
    if j.yoke_offset <= 0.5 * j.cross_pin_diameter:
        raise InputError(f"{where}.yoke_offset: must exceed half the cross-pin diameter "
                         f"({0.5 * j.cross_pin_diameter:g} m), got {j.yoke_offset!r}")


def validate_driveline(p: DriveLineParameters) -> None:
    """Check a ``DriveLineParameters``; InputError on the first bad field, named by its place
    in a case file (``joints[2].bend_deg``, 1-based as the joints are numbered)."""
    if not isinstance(p.joints, tuple) or len(p.joints) < 2:
        raise InputError(f"joints: two or more [[joints]] tables (one joint: the one-joint "
                         f"schema), got {len(p.joints) if isinstance(p.joints, tuple) else p.joints!r}")
    if not isinstance(p.shafts, tuple) or len(p.shafts) != len(p.joints) + 1:
        raise InputError(f"shafts: {len(p.joints) + 1} [[shafts]] tables (one more than "
                         f"joints), got {len(p.shafts) if isinstance(p.shafts, tuple) else p.shafts!r}")
    for k, s in enumerate(p.shafts):
        where = f"shafts[{k}]"
        if not isinstance(s, DriveShaft):
            raise InputError(f"{where}: a table of {', '.join(SHAFT_FIELDS)}, got {s!r}")
        number(f"{where}.length", s.length, what=" [m]")
        number(f"{where}.diameter", s.diameter, what=" [m]")
        number(f"{where}.bore", s.bore, low_open=False, high=s.diameter,
               what=f" [m], below {where}.diameter")
        integer(f"{where}.elements", s.elements)
    for i, j in enumerate(p.joints, start=1):
        _check_joint(f"joints[{i}]", j, p.shafts[i - 1:i + 1])
    if not isinstance(p.material, Material):
        raise InputError(f"material: a Material(E, density, poisson), got {p.material!r}")
    check_material("material", p.material)
    # the study's node count per joint (four yoke branches, two pins, three shared nodes)
    dofs = 6 * (sum(s.elements for s in p.shafts) + sum(
        4 * j.yoke_branch_elements + 2 * j.cross_pin_elements + 3 for j in p.joints))
    if dofs > MAX_DOFS:
        raise InputError(f"mesh: at most {MAX_DOFS} DOF (6 per node) in all, got {dofs}")
    check_supports(p)


def _rx(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def joint_geometry(p: DriveLineParameters) -> list[dict[str, np.ndarray]]:
    """Per joint, in the reference configuration (global frame, unit vectors, centre [m]):
    ``centre``, ``input_axis``, ``pin1``, ``pin2``, ``output_axis`` (module doc)."""
    frame, centre, pin2, out = np.eye(3), np.zeros(3), None, []
    for i, j in enumerate(p.joints):
        bend_frame = frame @ _rx(math.radians(math.fmod(j.plane_deg, 360.0)))
        input_axis = frame[:, 0]
        output_axis = bend_frame @ _ry(-math.radians(j.bend_deg))[:, 0]
        turn = _rx(math.radians(math.fmod(j.phase_deg, 360.0)))
        if pin2 is None:
            pin1 = bend_frame @ turn[:, 2]
        else:     # pin 2 of the joint before, turned by δ about the shaft between them
            pin1 = frame @ turn @ frame.T @ pin2
            shaft = p.shafts[i]
            centre = centre + (p.joints[i - 1].yoke_offset + shaft.length + j.yoke_offset) * input_axis
        pin2 = np.cross(pin1, output_axis)
        pin2 /= np.linalg.norm(pin2)
        out.append({"centre": centre, "input_axis": input_axis, "pin1": pin1, "pin2": pin2,
                    "output_axis": output_axis})
        frame = bend_frame @ _ry(-math.radians(j.bend_deg))
    return out


def _shaft_names(k: int, n_shafts: int) -> tuple[tuple[int, str], ...]:
    """Names of shaft k's nodes: ``shaft<k>.start`` (joints name the other starts) and
    ``shaft<k>.end``; the input's clamp and second node and the output's end keep the
    one-joint line's names, which the FRF and drive code read."""
    if k == 0:
        return ((0, "input_clamp"), (1, "driving_shaft_node2"), (-1, "shaft0.end"))
    return ((-1, "output_end"),) if k == n_shafts - 1 else ((-1, f"shaft{k}.end"),)


def segments(p: DriveLineParameters) -> list:
    """The segments of the line: shaft 0, joint 1, shaft 1, …, joint N, shaft N; joint i's
    nodes and parts are prefixed ``joint<i>.`` and it records the substructure ``joint<i>``."""
    m = p.material
    geometry = joint_geometry(p)
    out = []
    for k, shaft in enumerate(p.shafts):
        section = hollow_circle(shaft.diameter, shaft.bore, m.poisson)
        if k == 0:
            g, j = geometry[0], p.joints[0]
            normal = np.cross(g["pin1"], g["input_axis"])
            out.append(ShaftSegment(
                "shaft0", g["centre"] - j.yoke_offset * g["input_axis"], shaft.elements, section,
                m, normal, start=g["centre"] - (j.yoke_offset + shaft.length) * g["input_axis"],
                names=_shaft_names(0, len(p.shafts))))
            continue
        g, j = geometry[k - 1], p.joints[k - 1]
        name = f"joint{k}."
        pin_section = hollow_circle(j.cross_pin_diameter, 0.0, m.poisson)
        yoke = rectangle(j.yoke_width, j.yoke_height, m.poisson)
        joint = JointSegment(
            g["centre"], g["input_axis"], g["pin1"], g["pin2"], g["output_axis"],
            j.cross_pin_length, j.yoke_offset, (yoke, m), (pin_section, m), (yoke, m),
            j.yoke_branch_elements, j.cross_pin_elements, name=name,
            centre_name=f"{name}cross_centre", exit_name=f"shaft{k}.start",
            substructure=f"joint{k}")
        end = (geometry[k]["centre"] - p.joints[k].yoke_offset * g["output_axis"]
               if k < len(p.joints) else
               g["centre"] + (j.yoke_offset + shaft.length) * g["output_axis"])
        out += [joint, ShaftSegment(f"shaft{k}", end, shaft.elements, section, m,
                                    joint.output_normal, names=_shaft_names(k, len(p.shafts)))]
    return out


def build_driveline_mesh(p: DriveLineParameters) -> Mesh:
    """The beam mesh of the drive line ``p`` (validated parameters)."""
    stiffness = np.asarray(p.bearing_stiffness, dtype=float)
    return compose(segments(p), (p.input_end, stiffness), (p.output_end, stiffness))

