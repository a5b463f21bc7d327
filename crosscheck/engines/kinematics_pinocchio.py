"""Rigid Cardan joint rebuilt in Pinocchio: a kinematic tree closed by a bearing constraint.

Tree (all joint origins at the cross-pin centre, the global origin; X along the input shaft):

    universe --RX (input bearing, q0 = ψ)--> input shaft
             --RZ (pin 1, q1)-------------> cross
             --RY (pin 2, q2)-------------> output shaft

The output shaft's bearing is not part of the tree: it is a frame ``bearing`` fixed to the
universe whose x axis u = R_y(−α) e_x is the inclined output axis. The loop closes by

    g(q) = [y_out · u, z_out · u] = 0,

the output's transverse axes perpendicular to the bearing axis, i.e. its axis along u. The
bearing's positional constraint is left out on purpose: every body turns about the fixed
centre, so it would repeat what the tree already imposes (a redundant, rank-deficient row).

For each ψ the closure is solved by Newton's method on (q1, q2) with the Jacobian of g built
from Pinocchio's frame Jacobian, continued from the previous ψ. θ is read from the output
body's placement relative to the bearing frame; θ' from the constraint Jacobian (the velocity
q̇ that keeps ġ = 0 for ψ' = 1). No formula of ujfe.joint.kinematics enters.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from crosscheck.engines.loop_closure import close_loop


@dataclass(frozen=True)
class CardanModel:
    """The Pinocchio model, its data, and the ids of the frames the solver reads."""
    model: pin.Model
    data: pin.Data
    output_frame: int
    bearing_frame: int


@dataclass(frozen=True)
class PinocchioSweep:
    """Engine results along ψ: angles [rad], the velocity ratio [-], closure residual [-]."""
    psi: np.ndarray
    theta: np.ndarray
    speed_ratio: np.ndarray
    max_residual: float


def shaft_inertia(mass: float, radius: float, length: float, start: float) -> pin.Inertia:
    """Inertia of a solid shaft [kg, m] along the body x axis from x = start to start + length."""
    axial = 0.5 * mass * radius**2
    transverse = mass * (3.0 * radius**2 + length**2) / 12.0
    return pin.Inertia(mass, np.array([start + 0.5 * length, 0.0, 0.0]),
                       np.diag([axial, transverse, transverse]))


def build_model(alpha: float, output_inertia: pin.Inertia | None = None) -> CardanModel:
    """The tree of the module docstring for inclination α [rad].

    Input shaft and cross are massless (they do not matter for the kinematics, and a massless
    cross is what the closed-form driving torque assumes); the output shaft carries
    ``output_inertia`` (default: none) in its body frame, x along its axis.
    """
    model = pin.Model()
    model.gravity = pin.Motion.Zero()  # every body turns about the fixed centre; no weight
    origin = pin.SE3.Identity()
    input_joint = model.addJoint(0, pin.JointModelRX(), origin, "input_bearing")
    model.appendBodyToJoint(input_joint, pin.Inertia.Zero(), origin)
    cross_joint = model.addJoint(input_joint, pin.JointModelRZ(), origin, "pin1")
    model.appendBodyToJoint(cross_joint, pin.Inertia.Zero(), origin)
    output_joint = model.addJoint(cross_joint, pin.JointModelRY(), origin, "pin2")
    inertia = pin.Inertia.Zero() if output_inertia is None else output_inertia
    model.appendBodyToJoint(output_joint, inertia, origin)
    output_frame = model.addFrame(pin.Frame("output_shaft", output_joint, origin,
                                            pin.FrameType.OP_FRAME))
    bearing = pin.SE3(pin.exp3(np.array([0.0, -alpha, 0.0])), np.zeros(3))
    bearing_frame = model.addFrame(pin.Frame("output_bearing", 0, bearing, pin.FrameType.OP_FRAME))
    return CardanModel(model, model.createData(), output_frame, bearing_frame)


def _closure(cm: CardanModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Residual g(q) [-], its Jacobian dg/dq [1/rad] (2×3), and the output's angular Jacobian.

    With ω the output's angular velocity (world axes), d(y·u)/dt = (y × u)·ω, so the rows of
    dg/dq are (y × u)ᵀ J_ω and (z × u)ᵀ J_ω.
    """
    model, data = cm.model, cm.data
    pin.computeJointJacobians(model, data, q)  # also runs the forward kinematics
    pin.updateFramePlacements(model, data)
    rotation = data.oMf[cm.output_frame].rotation
    u = data.oMf[cm.bearing_frame].rotation[:, 0]
    j_omega = pin.getFrameJacobian(model, data, cm.output_frame, pin.LOCAL_WORLD_ALIGNED)[3:]
    y, z = rotation[:, 1], rotation[:, 2]
    residual = np.array([y @ u, z @ u])
    jacobian = np.vstack([np.cross(y, u) @ j_omega, np.cross(z, u) @ j_omega])
    return residual, jacobian, j_omega


def solve_closure(cm: CardanModel, psi: float, guess: np.ndarray) -> tuple[np.ndarray, float]:
    """Configuration q = (ψ, q1, q2) closing the loop at input angle ψ [rad], from ``guess``.

    Returns q and the final residual max-norm; raises RuntimeError if Newton does not converge.
    """
    q = np.array([psi, guess[1], guess[2]], dtype=float)
    q, norm, _ = close_loop(lambda x: _closure(cm, x), q, f"psi = {psi:.6g} rad")
    return q, norm


def loop_velocity(cm: CardanModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Joint velocity q̇ for ψ' = 1 rad/s that keeps the loop closed (dg/dq · q̇ = 0).

    Also returns dg/dq and the output's angular Jacobian J_ω (world axes) at q.
    """
    _, jacobian, j_omega = _closure(cm, q)
    rest = np.linalg.solve(jacobian[:, 1:], -jacobian[:, 0])
    return np.concatenate([[1.0], rest]), jacobian, j_omega


def output_angle_from_placement(cm: CardanModel) -> float:
    """θ [rad] in (−π, π]: the output's rotation about the bearing axis, from the placements.

    The output's rotation relative to the bearing frame is R_x(θ) once the loop is closed.
    """
    relative = cm.data.oMf[cm.bearing_frame].rotation.T @ cm.data.oMf[cm.output_frame].rotation
    return float(np.arctan2(relative[2, 1], relative[1, 1]))


def initial_guess(alpha: float) -> np.ndarray:
    """q at ψ = 0: pins along Z and Y, the output turned about pin 2 onto the bearing axis."""
    return np.array([0.0, 0.0, -alpha])


def sweep(alpha: float, psi: np.ndarray) -> PinocchioSweep:
    """Solve the loop along input angles ψ [rad] for α [rad], continuing from ψ = 0.

    ψ must start near 0 and move in small steps (say below 10°): each solve starts from the
    previous configuration, and θ is made continuous by adding the whole turn that keeps its
    step shortest.
    """
    cm = build_model(alpha)
    q = initial_guess(alpha)
    theta, ratio, worst = np.empty(len(psi)), np.empty(len(psi)), 0.0
    previous = 0.0
    for k, psi_k in enumerate(psi):
        q, residual = solve_closure(cm, float(psi_k), q)
        worst = max(worst, residual)
        qdot, _, j_omega = loop_velocity(cm, q)
        u = cm.data.oMf[cm.bearing_frame].rotation[:, 0]
        ratio[k] = u @ (j_omega @ qdot)
        raw = output_angle_from_placement(cm)
        previous = raw + 2.0 * np.pi * np.round((previous - raw) / (2.0 * np.pi))
        theta[k] = previous
    return PinocchioSweep(np.asarray(psi, dtype=float), theta, ratio, worst)


def driving_torque(alpha: float, psi: np.ndarray, input_speed: float,
                   output_inertia: pin.Inertia) -> np.ndarray:
    """Input torque [N·m] that keeps ψ' = ``input_speed`` [rad/s] constant, along ψ [rad].

    Constrained inverse dynamics with G = dg/dq: q̇ is ψ' times loop_velocity, q̈ = (0, q̈1,
    q̈2) solves g̈ = G q̈ + (g̈ at q̈ = 0) = 0, and RNEA gives the generalised forces τ_tree
    the tree alone would need for that motion. The bearing supplies Gᵀλ and only the input
    bearing is driven, so τ_tree = (τ_ψ, 0, 0) + Gᵀλ: rows 1–2 give λ, row 0 then τ_ψ.
    """
    cm = build_model(alpha, output_inertia)
    model, data = cm.model, cm.data
    q = initial_guess(alpha)
    torque = np.empty(len(psi))
    for k, psi_k in enumerate(psi):
        q, _ = solve_closure(cm, float(psi_k), q)
        unit_qdot, jacobian, _ = loop_velocity(cm, q)
        v = input_speed * unit_qdot
        drift = _closure_drift(cm, q, v)
        a = np.concatenate([[0.0], np.linalg.solve(jacobian[:, 1:], -drift)])
        tree = pin.rnea(model, data, q, v, a)
        multipliers = np.linalg.solve(jacobian[:, 1:].T, tree[1:])
        torque[k] = tree[0] - jacobian[:, 0] @ multipliers
    return torque


def _closure_drift(cm: CardanModel, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """g̈ at q̈ = 0 [1/s²]: the velocity-product part of the closure's second derivative.

    For a row (e × u)·ω with e a body axis, its rate is (e × u)·ω̇ + ((ω × e) × u)·ω; ω̇ at
    q̈ = 0 is the angular part of Pinocchio's frame acceleration.
    """
    model, data = cm.model, cm.data
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.updateFramePlacements(model, data)
    rotation = data.oMf[cm.output_frame].rotation
    u = data.oMf[cm.bearing_frame].rotation[:, 0]
    world = pin.LOCAL_WORLD_ALIGNED
    omega = pin.getFrameVelocity(model, data, cm.output_frame, world).angular
    omega_dot = pin.getFrameAcceleration(model, data, cm.output_frame, world).angular
    return np.array([np.cross(e, u) @ omega_dot + np.cross(np.cross(omega, e), u) @ omega
                     for e in (rotation[:, 1], rotation[:, 2])])
