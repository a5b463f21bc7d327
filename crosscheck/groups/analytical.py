"""Group ``analytical``: the native element and joint model against closed forms and contracts.

Closed forms from ``ujfe.analysis.references`` (Euler–Bernoulli roots, bars, the Timoshenko pinned
beam) on straight beams built from ujfe's own element, assembly and constraint functions;
contracts of the joint (220 free DOF, the zero-mode counts, invariance under a rigid motion
and a change of units, dense against sparse solver); the free joint's rigid-body mass and
inertia tensor against rigid prisms of the reference side's own layout
(``crosscheck.engines.reference_layout``).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import scipy.linalg as sla

import ujfe
from crosscheck.core.group import GroupOptions, GroupResult
from crosscheck.core.records import gate
from crosscheck.core.registry import Group
from crosscheck.engines.reference_layout import derive, rigid_body_inertia
from ujfe.analysis.modal import eigen_solve
from ujfe.analysis.references import (
    CANTILEVER_BETA_L,
    CLAMPED_END,
    FREE_FREE_BETA_L,
    PINNED_ENDS,
    bending_hz,
    clamped_free_bar_hz,
    nearest,
    straight_beam_modes,
    timoshenko_pinned_hz,
)
from ujfe.fe.assembly import global_matrices
from ujfe.fe.constraints import constraint_transformation, fixed_dofs, reduce
from ujfe.fe.mesh import PinJoint
from ujfe.fe.sections import Material, solid_circle

NAME = "analytical"
E, NU, RHO, LENGTH = 2.0e11, 0.3, 7850.0, 1.0
G = E / (2 * (1 + NU))
SHAFT = solid_circle(0.010, NU)
THICK = solid_circle(0.100, NU)            # L/d = 5 at 0.5 m: shear and rotary inertia matter
#: (id label, case, parameter changes): rect-yoke has Iy ≠ Iz in its yokes' rotary inertia, and
#: inclined its inertia tensor has products that the element frames must turn right
RIGID_BODY_CASES = (("case1", "case1", {}),
                    ("rect-yoke.alpha20.psi30", "rect-yoke", {"alpha_deg": 20.0, "psi_deg": 30.0}))
RIGID_BODY_TOLERANCE = 1e-9                # round-off: measured ≤ 4.7e-14 (both configurations)
CHECKS = [
    ("analytical.cantilever.bending.modeN", "clamped–free shaft, Euler–Bernoulli roots βL, modes 1–4"),
    ("analytical.free_free.bending.modeN", "free–free shaft, Euler–Bernoulli roots, modes 1–4"),
    ("analytical.torsion.modeN / axial.modeN", "clamped–free bar modes, 1–3"),
    ("analytical.timoshenko.modeN", "pinned thick beam, Timoshenko frequency equation, 1–3"),
    ("analytical.convergence_order", "observed order of the cubic element (≈ 4)"),
    ("analytical.case1.free_dofs", "220 free DOF at the study's discretisation"),
    ("analytical.caseN.zero_modes.*", "2 clamped, 6 + 2 free–free, 0 both ends clamped"),
    ("analytical.CASE.rigid_mass.* / CASE.rigid_inertia.*", "the free–free joint's zero modes carry "
     "the mass and inertia tensor of the reference layout's prisms (case1; rect-yoke inclined), "
     "1e-9"),
    ("analytical.invariance.*", "rigid motion, unit system, dense vs sparse"),
]


def _hz(omega2: np.ndarray) -> np.ndarray:
    return np.sqrt(np.clip(omega2, 0.0, None)) / (2 * np.pi)


def _classical(n_elements: int, fixed, n_modes: int) -> np.ndarray:
    return _hz(straight_beam_modes(SHAFT, E, NU, RHO, LENGTH, n_elements, fixed,
                                   "euler-bernoulli", n_modes=n_modes, rotary_inertia=False))


def beam_rows(result: GroupResult) -> None:
    """Straight beams against closed forms, with a table of every compared frequency."""
    records = []

    def compare(family: str, computed, expected, tolerance: float, detail: str) -> None:
        for mode, (value, exact) in enumerate(zip(computed, expected), start=1):
            check = gate(f"{NAME}.{family}.mode{mode}", NAME, "natural frequency [Hz]",
                         "closed form", value, exact, tolerance, detail=detail)
            result.checks.append(check)
            result.native[check.id] = float(value)
            records.append({"family": family, "mode": mode, "ujfe_hz": value,
                            "closed_form_hz": exact, "rel_error": check.error})

    # bending modes by position, not by nearest value: a missing or spurious mode shifts them.
    # A circular shaft bends alike in y and z, so its spectrum starts with pairs (the first
    # torsional and axial modes lie far above the fourth bending pair).
    euler = bending_hz(CANTILEVER_BETA_L[:4], E, SHAFT.Iz, RHO, SHAFT.A, LENGTH)
    cantilever = _classical(100, CLAMPED_END, 8)
    compare("cantilever.bending", cantilever[0::2], euler, 1e-6,
            "100 Euler–Bernoulli elements, no rotary inertia; modes 1, 3, 5, 7 of the spectrum "
            f"(their partners within {np.max(np.abs(cantilever[1::2] / cantilever[0::2] - 1)):.0e})")
    free = bending_hz(FREE_FREE_BETA_L[:4], E, SHAFT.Iz, RHO, SHAFT.A, LENGTH)
    free_free = _classical(100, [], 14)
    result.checks.append(gate(f"{NAME}.free_free.rigid_modes", NAME, "modes below 1e-3 of the "
                              "first bending mode", "6 rigid-body modes",
                              int(np.sum(free_free < 1e-3 * free[0])), 6, 0, "abs"))
    compare("free_free.bending", free_free[6::2], free, 1e-6,
            "100 elements; modes 7, 9, 11, 13 of the spectrum, after the 6 rigid-body modes")
    bars = _classical(200, CLAMPED_END, 60)
    for family, modulus in (("torsion", G), ("axial", E)):
        exact = clamped_free_bar_hz(3, modulus, RHO, LENGTH)
        compare(family, nearest(bars, exact), exact, 1e-4, "200 linear elements, error (kh)²/24")
    exact = timoshenko_pinned_hz(3, E, G, RHO, THICK, 0.5)
    coarse, fine = (nearest(_hz(straight_beam_modes(THICK, E, NU, RHO, 0.5, n, PINNED_ENDS,
                                                    "timoshenko", n_modes=20)), exact)
                    for n in (60, 120))
    compare("timoshenko", fine + (fine - coarse) / 3, exact, 1e-5,
            "Richardson from 60 and 120 elements (φ ∝ 1/h² makes it h²)")
    errors = [abs(nearest(_classical(n, CLAMPED_END, 8), euler[1:2])[0] - euler[1]) / euler[1]
              for n in (4, 8, 16)]
    order = float(np.mean(np.log2(np.array(errors[:-1]) / np.array(errors[1:]))))
    result.checks.append(gate(f"{NAME}.convergence_order", NAME, "observed order [-]",
                              "cubic Hermite theory", order, 4.0, 0.2, "abs",
                              "cantilever mode 2 at 4, 8, 16 elements"))
    result.tables["analytical_beams"] = pd.DataFrame(records)


def _moved_frequencies(mesh, rotation: np.ndarray, shift: np.ndarray, n: int) -> np.ndarray:
    moved = replace(mesh, nodes=mesh.nodes @ rotation.T + shift, frames=mesh.frames @ rotation.T,
                    pin_joints=tuple(PinJoint(j.name, j.yoke_node, j.pin_node, rotation @ j.axis)
                                     for j in mesh.pin_joints))
    K, M = global_matrices(moved, "timoshenko")
    T = constraint_transformation(len(moved.nodes), moved.pin_joints, fixed_dofs(moved))
    return _hz(eigen_solve(reduce(K, T), reduce(M, T), n)[0])


def rigid_body_rows(label: str, case: str, changes: dict, result: GroupResult) -> None:
    """The free–free joint's rigid-body mass and inertia tensor, ujfe's reduced M against the
    prisms of the reference layout (``reference_layout.derive``: sections by sectionproperties,
    frames from the geometry; ``rigid_body_inertia``). A consistent beam mass matrix holds a
    rigid motion exactly, so they agree to round-off; a wrong translational, rotary or torsional
    mass term in the element does not (rotary-inertia terms weigh ~1e-2 of J_xx)."""
    free = ujfe.load_case(case, input_end="free", output_end="free", **changes)
    mesh = free.mesh
    mass, inertia = rigid_body_inertia(derive(mesh, free.params))
    n_zero = free.zero_mode_count
    modes = free.modal(n_zero)
    T = free.T.toarray()
    rigid = []
    for kind in ("translation", "rotation"):
        for axis in range(3):
            w = np.eye(3)[axis]
            u = np.zeros((len(mesh.nodes), 6))
            if kind == "translation":
                u[:, :3] = w
            else:
                u[:, :3], u[:, 3:] = np.cross(w, mesh.nodes), w
            rigid.append(sla.lstsq(T, u.ravel())[0])
    # projected on the zero modes: the rigid motions must lie in their span as well
    P = modes.vectors.T @ (free.M_reduced @ np.array(rigid).T)
    energy = P.T @ P
    detail = (f"{label} free–free, rigid motions projected on its {n_zero} zero modes; reference "
              f"from the reference layout (sections by sectionproperties, frames from the "
              f"geometry); tolerance: round-off")
    for axis, name in enumerate("xyz"):
        result.checks.append(gate(
            f"{NAME}.{label}.rigid_mass.{name}", NAME, "rigid-body mass [kg]",
            "Σ ρAL of the reference layout", float(energy[axis, axis]), mass,
            RIGID_BODY_TOLERANCE, detail=detail))
    J = energy[3:, 3:]
    scale = np.sqrt(np.outer(np.diag(inertia), np.diag(inertia)))
    for i, j in ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)):
        pair = "xyz"[i] + "xyz"[j]
        error = abs(J[i, j] - inertia[i, j]) / scale[i, j]
        result.checks.append(gate(
            f"{NAME}.{label}.rigid_inertia.{pair}", NAME,
            f"rigid-body inertia J_{pair} about the origin [kg m²]",
            "rigid prisms of the reference layout", float(J[i, j]), float(inertia[i, j]),
            RIGID_BODY_TOLERANCE, "abs", detail + f"; error relative to √(J_ii J_jj) = "
            f"{scale[i, j]:.4g} kg m²", error=float(error)))


def joint_rows(result: GroupResult) -> None:
    """Contracts of the assembled joint."""
    add = result.checks.append
    case1 = ujfe.load_case("case1")
    add(gate(f"{NAME}.case1.free_dofs", NAME, "free DOF", "the study (220)",
             case1.free_dofs, 220, 0, "abs"))
    for label, changes, expected in (("clamped", {}, 2), ("free_free", {"input_end": "free"}, 8),
                                     ("both_clamped", {"output_end": "clamped"}, 0)):
        for case in ("case1", "case2", "case3", "case4"):
            model = ujfe.load_case(case, **changes)
            w2 = model.modal(expected + 1).omega2
            gap = float(np.max(np.abs(w2[:expected]), initial=0.0) / w2[expected])
            add(gate(f"{NAME}.{case}.zero_modes.{label}", NAME, "zero-frequency modes",
                     "rigid-body kinematics", model.zero_mode_count, expected, 0, "abs",
                     f"|ω²| of the zero modes / first elastic ω² = {gap:.1e}"))

    for label, case, changes in RIGID_BODY_CASES:
        rigid_body_rows(label, case, changes, result)

    base = case1.modal(30).elastic_frequencies_hz
    rotation = sla.expm(np.cross(np.eye(3), np.array([0.3, -1.1, 0.7])))
    moved = _moved_frequencies(case1.mesh, rotation, np.array([3.0, -2.0, 5.0]), 30)[2:]
    add(gate(f"{NAME}.invariance.rigid_motion", NAME, "max relative change", "invariance",
             float(np.max(np.abs(moved - base) / base)), 0.0, 1e-7, "abs",
             "30 modes of case1 after a rotation and translation of the whole model"))
    p = case1.params
    lengths = ("input_shaft_length", "output_shaft_length", "cross_pin_length", "yoke_offset",
               "input_shaft_diameter", "output_shaft_diameter", "cross_pin_diameter",
               "yoke_width", "yoke_height")
    # ω ∝ √(E/ρ) / L: lengths ×2 with E ×4 is the same joint in other units (mm, tonne,
    # MPa themselves lie outside the documented SI ranges, docs/cases.md)
    mm = replace(p, **{f: getattr(p, f) * 2.0 for f in lengths},
                 materials={c: Material(m.E * 4.0, m.density, m.poisson)
                            for c, m in p.materials.items()})
    in_mm = ujfe.Model(mm).modal(30).elastic_frequencies_hz
    add(gate(f"{NAME}.invariance.unit_system", NAME, "max relative change", "invariance",
             float(np.max(np.abs(in_mm - base) / base)), 0.0, 1e-7, "abs",
             "case1 rescaled: lengths ×2, E ×4"))
    fine = ujfe.load_case("case1", refine=2)
    dense = eigen_solve(fine.K_reduced, fine.M_reduced, 24, "dense")[0][2:]
    sparse = eigen_solve(fine.K_reduced, fine.M_reduced, 24, "sparse")[0][2:]
    add(gate(f"{NAME}.invariance.dense_vs_sparse", NAME, "max relative difference",
             "dense LAPACK", float(np.max(np.abs(sparse - dense) / dense)), 0.0, 1e-7, "abs",
             "22 elastic modes of case1 at 2× mesh"))
    for mode, f in enumerate(base, start=3):
        result.native[f"{NAME}.case1.mode{mode:02d}"] = float(f)


def run(options: GroupOptions) -> GroupResult:
    result = GroupResult()
    beam_rows(result)
    joint_rows(result)
    return result


GROUP = Group(NAME, "native model against closed forms and contracts", run,
              checks=tuple(CHECKS), order=10, cost=0.2)
