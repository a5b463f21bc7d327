"""The reference side's own description of a shaft–U-joint beam model, derived independently.

A ujfe mesh carries element frames, section constants, pin axes and supports, all of them
ujfe's derivations: a reference that copied them would repeat every mistake in them. Here only
the mesh's *topology and positions* are read — ``nodes`` (n, 3) [m], ``elements`` (n_el, 2),
``part`` (n_el,) names and the ``(yoke_node, pin_node)`` pair of each pin joint — together
with the case parameters (``ujfe.joint.parameters.JointParameters`` or, for a drive line of
several joints, ``ujfe.joint.driveline.DriveLineParameters``, read by attribute: dimensions,
materials, supports). A joint's parts are ``input_yoke``, ``cross_pin``, ``output_yoke``
(``joint<i>.`` before them in a drive line) between the shafts ``input_shaft`` and
``output_shaft`` (``shaft<i−1>`` and ``shaft<i>``). Everything else is derived on this side:

* sections from ``crosscheck.engines.sections`` (sectionproperties): each yoke a rectangle of
  ``yoke_width`` (normal to its yoke's plane, local y) × ``yoke_height`` (in that plane,
  local z); the cross pin a circle of ``cross_pin_diameter``; each shaft a circle of its
  diameter with its bore;
* materials per part from the parameters, G = E / 2(1 + ν) computed here;
* element frames from the geometry: local x from the element's two nodes; local y of a yoke
  branch the normal of its yoke's plane, that of the yoke's two tips and its shaft's axis
  (shaft axis from the shaft's end nodes); local y of a shaft the normal of its own yoke's
  plane; local y of a pin the axis of the shaft on its yoke's side, made normal to the pin;
* each pin axis from the pin's own nodes: the pin-end node and the cross centre (the node
  where the pin elements meet four at a time);
* supports at the line's two free ends (the shaft nodes with one element), kind and springs
  from ``input_end``, ``output_end``, ``bearing_stiffness``.

Units SI, global frame of REFERENCE.md §2.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from crosscheck.engines.sections import SectionConstants, circle_constants, rectangle_constants

SHAFTS = {"input_shaft": ("input_shaft_diameter", "input_shaft_bore", "input_end"),
          "output_shaft": ("output_shaft_diameter", "output_shaft_bore", "output_end")}
YOKES = ("input_yoke", "output_yoke")
PIN = "cross_pin"
SECTION_KEYS = ("E", "G", "rho", "A", "Iy", "Iz", "J", "kappa_y", "kappa_z")
#: a yoke's branches must lie in the plane of its tips and shaft axis to this (relative)
PLANE_TOLERANCE = 1.0e-9


@dataclass(frozen=True)
class Pin:
    """A frictionless pin: ``pin_node`` shares ``yoke_node``'s translations and the rotations
    normal to ``axis`` (unit, global)."""
    yoke_node: int
    pin_node: int
    axis: np.ndarray


@dataclass(frozen=True)
class Bearing:
    """A support of ``node``: ``clamped`` (6 DOF), ``pinned`` (3 translations) or
    ``elastic`` (diagonal springs ``stiffness`` (6,) [N/m, N m/rad] to ground, global axes)."""
    node: int
    kind: str
    stiffness: np.ndarray


@dataclass(frozen=True)
class BeamLayout:
    """What an engine needs to rebuild the beam model: ``nodes`` (n, 3) [m], ``elements``
    (n_el, 2), ``part`` (n_el,), ``frames`` (n_el, 3, 3) local axes as rows (x, y, z) in global
    coordinates, ``sections`` per-element arrays of ``SECTION_KEYS`` (SI), ``pins``,
    ``bearings``, ``node_of`` the node ids in the mesh it came from."""
    nodes: np.ndarray
    elements: np.ndarray
    part: np.ndarray
    frames: np.ndarray
    sections: dict
    pins: tuple
    bearings: tuple
    node_of: np.ndarray


def unit(v) -> np.ndarray:
    """``v`` / |v|."""
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def frame_from(axis, y_hint) -> np.ndarray:
    """Rows x, y, z: x along ``axis``, y the part of ``y_hint`` normal to it (Gram–Schmidt)."""
    x = unit(axis)
    y = unit(np.asarray(y_hint, dtype=float) - (np.asarray(y_hint) @ x) * x)
    return np.array([x, y, np.cross(x, y)])


def degree(elements: np.ndarray, n_nodes: int) -> np.ndarray:
    """Number of elements at each node."""
    return np.bincount(elements.ravel(), minlength=n_nodes)


def part_nodes(elements: np.ndarray, part: np.ndarray, name: str) -> np.ndarray:
    """Node ids of the elements of ``name``."""
    return np.unique(elements[part == name])


def yoke_normal(nodes, elements, part, yoke: str, axis: np.ndarray) -> np.ndarray:
    """Unit normal of a yoke's plane: (tip₁ − tip₂) × shaft axis, tips its two nodes that no
    other element reaches; raises ``ValueError`` when a yoke node leaves that plane."""
    own = elements[part == yoke]
    tips = np.flatnonzero((degree(own, len(nodes)) == 1) & (degree(elements, len(nodes)) == 1))
    if len(tips) != 2:
        raise ValueError(f"{yoke}: two branch tips expected, got {list(tips)}")
    normal = unit(np.cross(nodes[tips[0]] - nodes[tips[1]], axis))
    span = np.ptp(nodes[np.unique(own)], axis=0).max()
    offset = np.abs((nodes[np.unique(own)] - nodes[tips[0]]) @ normal).max()
    if offset > PLANE_TOLERANCE * span:
        raise ValueError(f"{yoke}: branches leave the plane of its tips and shaft axis by "
                         f"{offset:.3g} m")
    return normal


def cross_centre(nodes, elements, part, pin: str = PIN) -> int:
    """The node where the elements of the cross ``pin`` meet four at a time (both pins)."""
    centre = np.flatnonzero(degree(elements[part == pin], len(nodes)) == 4)
    if len(centre) != 1:
        raise ValueError(f"{pin}: one node with four pin elements expected, got {list(centre)}")
    return int(centre[0])


def half_pins(elements, part, centre: int, n_nodes: int, pin: str = PIN) -> np.ndarray:
    """Per node: the index of the half pin (pin elements joined at nodes other than the
    centre) it lies on, −1 off the pin; union–find over the pin elements."""
    parent = np.arange(n_nodes)

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b in elements[part == pin]:
        if centre not in (a, b):
            parent[root(a)] = root(b)
    label = np.full(n_nodes, -1)
    on_pin = part_nodes(elements, part, pin)
    for n in on_pin:
        if n != centre:
            label[n] = root(n)
    return label


@dataclass(frozen=True)
class JointParts:
    """One joint's part names and the shafts on either side (``prefix`` ``joint<i>.`` in a
    drive line, empty for one joint)."""
    prefix: str
    input_shaft: str
    output_shaft: str

    @property
    def yokes(self) -> tuple[str, str]:
        return f"{self.prefix}input_yoke", f"{self.prefix}output_yoke"

    @property
    def pin(self) -> str:
        return f"{self.prefix}{PIN}"


def joints_of(params) -> list[JointParts]:
    """The joints of a case, in order along the line."""
    if hasattr(params, "joints"):
        return [JointParts(f"joint{i}.", f"shaft{i - 1}", f"shaft{i}")
                for i in range(1, len(params.joints) + 1)]
    return [JointParts("", *SHAFTS)]


def _part_spec(params, name: str) -> tuple[str, tuple[float, float], object]:
    """(shape, dimensions [m], material) of part ``name`` from the case parameters."""
    if hasattr(params, "joints"):            # a drive line: one material, per-joint dims
        material = params.material
        if name.startswith("shaft"):
            shaft = params.shafts[int(name[5:])]
            return "circle", (shaft.diameter, shaft.bore), material
        index, _, base = name.partition(".")
        joint = params.joints[int(index[5:]) - 1]
    else:
        material, base, joint = params.materials[name], name, params
        if name in SHAFTS:
            diameter, bore, _ = SHAFTS[name]
            return "circle", (getattr(params, diameter), getattr(params, bore)), material
    if base in YOKES:
        return "rectangle", (joint.yoke_width, joint.yoke_height), material
    if base == PIN:
        return "circle", (joint.cross_pin_diameter, 0.0), material
    raise ValueError(f"part: a shaft, yoke or cross pin, got {name!r}")


def reference_constants_of(params, name: str) -> SectionConstants:
    """sectionproperties' constants of part ``name``'s section, from the case parameters:
    yokes ``yoke_width`` (local y, normal to the yoke's plane) × ``yoke_height``, the cross pin
    a solid circle, each shaft a circle with its bore."""
    shape, (a, b), material = _part_spec(params, name)
    nu = float(material.poisson)
    if shape == "rectangle":
        return rectangle_constants(float(a), float(b), nu)
    return circle_constants(float(a), float(b), nu)


def section_of(params, name: str) -> dict:
    """Material and section constants (SI) of part ``name`` from the case parameters."""
    material = _part_spec(params, name)[2]
    nu = float(material.poisson)
    s = reference_constants_of(params, name)
    E = float(material.E)
    return {"E": E, "G": E / (2.0 * (1.0 + nu)), "rho": float(material.density), "A": s.A,
            "Iy": s.Iy, "Iz": s.Iz, "J": s.J, "kappa_y": s.kappa_y, "kappa_z": s.kappa_z}


def shaft_axis(nodes, elements, part, shaft: str, yoke: str) -> np.ndarray:
    """Unit axis of a straight shaft, from its far end to the end where ``yoke`` is rooted
    (its end nodes are those with one of its elements)."""
    ends = np.flatnonzero(degree(elements[part == shaft], len(nodes)) == 1)
    root = np.isin(ends, part_nodes(elements, part, yoke))
    if len(ends) != 2 or root.sum() != 1:
        raise ValueError(f"{shaft}: a straight member with one end at {yoke}, got ends "
                         f"{list(ends)}")
    return unit(nodes[ends[root][0]] - nodes[ends[~root][0]])


def derive(mesh, params) -> BeamLayout:
    """The layout of a drive line of one or more joints from a ujfe mesh's topology and
    positions and its case parameters (module docstring); ujfe's frames, sections, pin axes
    and supports unread."""
    nodes = np.asarray(mesh.nodes, dtype=float)
    elements = np.asarray(mesh.elements, dtype=int)
    part = np.asarray(mesh.part)
    joints = joints_of(params)
    # a circle's section axes do not matter; a yoke's do: its local y is its plane's normal
    hint = {}
    centre_of, half_of, shaft_of_half, joint_of_yoke = {}, {}, {}, {}
    for joint in joints:
        for yoke, shaft in zip(joint.yokes, (joint.input_shaft, joint.output_shaft)):
            axis = shaft_axis(nodes, elements, part, shaft, yoke)
            hint[yoke] = yoke_normal(nodes, elements, part, yoke, axis)
            hint.setdefault(shaft, hint[yoke])
            for n in part_nodes(elements, part, yoke):
                joint_of_yoke[int(n)] = (joint, axis)
        centre = cross_centre(nodes, elements, part, joint.pin)
        centre_of[joint.pin] = centre
        half_of[joint.pin] = half_pins(elements, part, centre, len(nodes), joint.pin)
    pins = []
    for pin_joint in mesh.pin_joints:
        yoke_node, pin_node = int(pin_joint.yoke_node), int(pin_joint.pin_node)
        joint, axis = joint_of_yoke[yoke_node]
        pins.append(Pin(yoke_node, pin_node, unit(nodes[pin_node] - nodes[centre_of[joint.pin]])))
        shaft_of_half[(joint.pin, half_of[joint.pin][pin_node])] = axis
    frames = np.empty((len(elements), 3, 3))
    for e, (a, b) in enumerate(elements):
        name = part[e]
        if name in centre_of:
            pin_node = a if a != centre_of[name] else b
            y_hint = shaft_of_half[(name, half_of[name][pin_node])]
        else:
            y_hint = hint[name]
        frames[e] = frame_from(nodes[b] - nodes[a], y_hint)
    per_part = {name: section_of(params, name) for name in np.unique(part)}
    sections = {k: np.array([per_part[name][k] for name in part]) for k in SECTION_KEYS}
    free = np.flatnonzero(degree(elements, len(nodes)) == 1)
    shaft_free = {}
    for shaft in (joints[0].input_shaft, joints[-1].output_shaft):
        ends = [n for n in part_nodes(elements, part, shaft) if n in set(free)]
        if len(ends) != 1:
            raise ValueError(f"{shaft}: a straight member with one free end, got ends {ends}")
        shaft_free[shaft] = int(ends[0])
    bearings = []
    for shaft, end in ((joints[0].input_shaft, "input_end"), (joints[-1].output_shaft, "output_end")):
        kind = getattr(params, end)
        if kind != "free":
            stiffness = (np.asarray(params.bearing_stiffness, dtype=float) if kind == "elastic"
                         else np.zeros(6))
            bearings.append(Bearing(shaft_free[shaft], kind, stiffness))
    return BeamLayout(nodes, elements, part, frames, sections, tuple(pins), tuple(bearings),
                      np.arange(len(nodes)))


def rigid_body_inertia(layout: BeamLayout) -> tuple[float, np.ndarray]:
    """(mass [kg], inertia tensor about the global origin [kg m²]) of the layout's elements
    taken as rigid straight prisms: each of length L, area A, second moments Iy, Iz and density
    ρ about its own centroid, in its local frame, diag(ρ L (Iy + Iz), ρ (A L³/12 + Iy L),
    ρ (A L³/12 + Iz L)), turned to global axes and moved to the origin (parallel axes). The
    beam elements reproduce a rigid motion exactly, so a model's kinetic energy of a rigid
    rotation ω is ½ ωᵀ J ω with this J (translation: ½ m v²)."""
    a, b = layout.nodes[layout.elements[:, 0]], layout.nodes[layout.elements[:, 1]]
    length = np.linalg.norm(b - a, axis=1)
    s = layout.sections
    mass = s["rho"] * s["A"] * length
    own = np.zeros((len(length), 3, 3))
    own[:, 0, 0] = s["rho"] * length * (s["Iy"] + s["Iz"])
    own[:, 1, 1] = s["rho"] * (s["A"] * length**3 / 12.0 + s["Iy"] * length)
    own[:, 2, 2] = s["rho"] * (s["A"] * length**3 / 12.0 + s["Iz"] * length)
    turned = np.swapaxes(layout.frames, 1, 2) @ own @ layout.frames      # Fᵀ J F, F rows x, y, z
    c = 0.5 * (a + b)
    shifted = mass[:, None, None] * (np.einsum("ei,ei->e", c, c)[:, None, None] * np.eye(3)
                                     - c[:, :, None] * c[:, None, :])
    return float(mass.sum()), (turned + shifted).sum(axis=0)


def sublayout(layout: BeamLayout, parts) -> BeamLayout:
    """The elements of ``parts`` with the pins and bearings whose nodes all remain, nodes
    renumbered from 0 (``node_of`` maps back); e.g. ``['input_shaft']``, the clamped shaft."""
    keep = np.flatnonzero(np.isin(layout.part, list(parts)))
    used = np.unique(layout.elements[keep])
    new = {int(old): i for i, old in enumerate(used)}
    pins = tuple(Pin(new[p.yoke_node], new[p.pin_node], p.axis) for p in layout.pins
                 if p.yoke_node in new and p.pin_node in new)
    bearings = tuple(Bearing(new[b.node], b.kind, b.stiffness) for b in layout.bearings
                     if b.node in new)
    return BeamLayout(layout.nodes[used], np.vectorize(new.get)(layout.elements[keep]),
                      layout.part[keep], layout.frames[keep],
                      {k: v[keep] for k, v in layout.sections.items()}, pins, bearings,
                      layout.node_of[used])


def placement_errors(mesh, params) -> dict[str, float]:
    """How far a one-joint mesh's node positions are from where the case parameters put them
    (REFERENCE.md §2, written here on its own): pin 1 along R_x(ψ) e_z and pin 2 normal to it
    and to the output axis (cos α, 0, sin α), each pin end ``cross_pin_length``/2 from the
    cross centre, each shaft end ``yoke_offset`` from it, each shaft its length long. Lengths
    relative to the cross-pin length, directions as |1 − cos| — both zero but for round-off."""
    nodes = np.asarray(mesh.nodes, dtype=float)
    named = mesh.named
    alpha, psi = np.radians(params.alpha_deg), np.radians(params.psi_deg % 360.0)
    pin1 = np.array([0.0, -np.sin(psi), np.cos(psi)])
    output_axis = np.array([np.cos(alpha), 0.0, np.sin(alpha)])
    centre = nodes[named["cross_centre"]]
    pins = {j.name: nodes[j.pin_node] - centre for j in mesh.pin_joints}
    half = 0.5 * params.cross_pin_length

    def distance(a: str, b: str) -> float:
        return float(np.linalg.norm(nodes[named[a]] - nodes[named[b]]))
    lengths = [abs(np.linalg.norm(v) - half) for v in pins.values()]
    lengths += [abs(distance("input_shaft_end", "cross_centre") - params.yoke_offset),
                abs(distance("output_shaft_start", "cross_centre") - params.yoke_offset),
                abs(distance("input_clamp", "input_shaft_end") - params.input_shaft_length),
                abs(distance("output_end", "output_shaft_start") - params.output_shaft_length)]
    shaft_out = unit(nodes[named["output_end"]] - nodes[named["output_shaft_start"]])
    pin2 = unit(pins["pin2+"])
    return {"lengths": max(lengths) / params.cross_pin_length,
            "pin1_direction": float(1.0 - unit(pins["pin1+"]) @ pin1),
            "output_axis": float(1.0 - shaft_out @ output_axis),
            "pin2_normal": float(max(abs(pin2 @ pin1), abs(pin2 @ output_axis)))}
