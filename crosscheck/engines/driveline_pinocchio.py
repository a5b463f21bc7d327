"""A drive line of N Cardan joints rebuilt in Pinocchio: a kinematic tree closed by bearings.

The reference configuration is built from the case's parameters alone (bend β_i, bend-plane
angle γ_i, yoke phase δ_i, lengths; conventions of ``ujfe.joint.driveline``'s module doc) with
Pinocchio's exponential map: F_0 = I, L_i = F_{i−1} exp(γ_i e_x), output axis
b_i = L_i exp(−β_i e_y) e_x, F_i = L_i exp(−β_i e_y); pin 1 of joint 1 is L_1 exp(δ_1 e_x) e_z,
pin 1 of joint i ≥ 2 is exp(δ_i b_{i−1}) applied to pin 2 of joint i−1; pin 2 = pin 1 × b_i,
normalised. Joint centres are spaced by yoke offset + shaft length + yoke offset.

Tree (every body frame world-aligned at q = 0, joints at the cross centres):
universe —revolute about X (q0 = φ)→ shaft 0 —pin 1 of joint 1→ cross 1 —pin 2→ shaft 1 —pin 1
of joint 2 (at its centre, carried by shaft 1)→ cross 2 → … → shaft N. The loop closes by the
bearings of shafts 1 … N: each keeps its axis on its reference axis b_k, two equations
[y_k · R_k b_k, z_k · R_k b_k] = 0 (y_k, z_k normal to b_k), 2N equations for the 2N pin
angles. With each shaft's axis held, every cross centre stays put, so the positional part of
the bearings would only repeat them. No ujfe formula enters: θ_N is read from shaft N's
placement, θ_N' from the constraint Jacobian.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from crosscheck.engines.loop_closure import close_loop

EX, EY, EZ = np.eye(3)
JERK_STEP = 1e-3          # rad, of the central differences in ``output_jerk``


@dataclass(frozen=True)
class Line:
    """Reference geometry: per joint ``centres`` (N, 3) [m], ``pin1``, ``pin2``, ``axes``
    (N + 1, 3) shaft axes (unit, world)."""
    centres: np.ndarray
    pin1: np.ndarray
    pin2: np.ndarray
    axes: np.ndarray


def reference_line(bends, planes, phases, spacings) -> Line:
    """The reference configuration from β_i, γ_i, δ_i [rad] and the distances between
    successive cross centres [m] (N − 1 of them)."""
    frame, pins1, pins2, axes, centres = np.eye(3), [], [], [EX], [np.zeros(3)]
    for i, (beta, gamma, delta) in enumerate(zip(bends, planes, phases)):
        bend_frame = frame @ pin.exp3(gamma * EX)
        frame = bend_frame @ pin.exp3(-beta * EY)
        if i == 0:
            p1 = bend_frame @ pin.exp3(delta * EX) @ EZ
        else:
            p1 = pin.exp3(delta * axes[-1]) @ pins2[-1]
            centres.append(centres[-1] + spacings[i - 1] * axes[-1])
        p2 = np.cross(p1, frame[:, 0])
        pins1.append(p1)
        pins2.append(p2 / np.linalg.norm(p2))
        axes.append(frame[:, 0].copy())
    return Line(np.array(centres), np.array(pins1), np.array(pins2), np.array(axes))


def _normal_pair(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    helper = EZ if abs(axis[2]) < 0.9 else EY
    y = np.cross(helper, axis)
    y /= np.linalg.norm(y)
    return y, np.cross(axis, y)


class DriveLine:
    """The Pinocchio model of ``line``: ``close(phi)`` solves the loop, ``sample`` sweeps."""

    def __init__(self, line: Line):
        self.line = line
        model = pin.Model()
        parent, origin = 0, np.zeros(3)
        self.shaft_joints = []
        joint = model.addJoint(parent, pin.JointModelRX(), pin.SE3.Identity(), "shaft0")
        parent = joint
        for i, centre in enumerate(line.centres):
            for name, axis in (("pin1", line.pin1[i]), ("pin2", line.pin2[i])):
                placement = pin.SE3(np.eye(3), centre - origin)
                parent = model.addJoint(parent, pin.JointModelRevoluteUnaligned(axis), placement,
                                        f"joint{i + 1}.{name}")
                origin = centre
                model.appendBodyToJoint(parent, pin.Inertia.Identity(), pin.SE3.Identity())
            self.shaft_joints.append(parent)
        self.model, self.data = model, model.createData()
        self.normals = [_normal_pair(axis) for axis in line.axes[1:]]

    def _closure(self, q: np.ndarray):
        pin.forwardKinematics(self.model, self.data, q)
        pin.computeJointJacobians(self.model, self.data, q)
        g, rows = [], []
        for joint, axis, (y, z) in zip(self.shaft_joints, self.line.axes[1:], self.normals):
            turned = self.data.oMi[joint].rotation @ axis
            omega = pin.getJointJacobian(self.model, self.data, joint,
                                         pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[3:]
            for n in (y, z):
                g.append(n @ turned)
                rows.append(np.cross(turned, n) @ omega)     # d(n·Rb) = n·(ω × Rb)
        return np.array(g), np.array(rows)

    def close(self, phi: float, guess: np.ndarray) -> tuple[np.ndarray, float]:
        """q on the loop at input angle φ [rad], Newton on the pin angles from ``guess``."""
        q = guess.copy()
        q[0] = phi
        q, residual, _ = close_loop(self._closure, q, f"phi = {phi:.6g} rad")
        return q, residual

    def output_angle_and_ratio(self, q: np.ndarray) -> tuple[float, float]:
        """θ_N [rad] (in (−π, π], from shaft N's rotation about its axis) and θ_N'/φ' [-]."""
        _, C = self._closure(q)
        qdot = np.concatenate([[1.0], -np.linalg.solve(C[:, 1:], C[:, 0])])
        joint, axis = self.shaft_joints[-1], self.line.axes[-1]
        R = self.data.oMi[joint].rotation
        omega = pin.getJointJacobian(self.model, self.data, joint,
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[3:] @ qdot
        sin = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) @ axis
        return float(np.arctan2(sin, 0.5 * (np.trace(R) - 1.0))), float(axis @ omega)

    def output_acceleration(self, q: np.ndarray) -> float:
        """θ_N'' [1/rad] = d²θ_N/dφ² on the loop at ``q``: the shaft turning at φ' = 1, φ'' = 0.

        The bearing equations twice differentiated, n·(α_k × R_k b_k + ω_k × (ω_k × R_k b_k))
        = 0, with α_k = J_k q'' + α_k⁰ and α_k⁰ Pinocchio's angular acceleration at q'' = 0
        (``forwardKinematics`` with q, q', 0), solved for the pin angles' q''; θ_N'' = b_N·α_N."""
        _, C = self._closure(q)
        qdot = np.concatenate([[1.0], -np.linalg.solve(C[:, 1:], C[:, 0])])
        pin.forwardKinematics(self.model, self.data, q, qdot, np.zeros(self.model.nv))
        rhs, drift, jac = [], [], []
        for joint, axis, (y, z) in zip(self.shaft_joints, self.line.axes[1:], self.normals):
            R = self.data.oMi[joint].rotation
            turned = R @ axis
            J = pin.getJointJacobian(self.model, self.data, joint,
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[3:]
            omega, alpha0 = J @ qdot, R @ self.data.a[joint].angular
            drift.append(alpha0)
            jac.append(J)
            for n in (y, z):
                rhs.append(-np.cross(turned, n) @ alpha0 - n @ np.cross(omega, np.cross(omega, turned)))
        qddot = np.concatenate([[0.0], np.linalg.solve(C[:, 1:], np.array(rhs))])
        return float(self.line.axes[-1] @ (jac[-1] @ qddot + drift[-1]))

    def output_jerk(self, phi: float, q: np.ndarray) -> float:
        """d³θ_N/dφ³ [1/rad²] at input angle φ [rad]: central differences of
        ``output_acceleration`` with steps ``JERK_STEP`` and twice it, Richardson-combined
        (error O(h⁴) ≈ 1e-13, round-off ε θ_N″/h ≈ 1e-14), the loop closed at each point
        from ``q``, the loop at φ."""
        def acc(offset: float) -> float:
            return self.output_acceleration(self.close(phi + offset, q)[0])
        h = JERK_STEP
        d1, d2 = ((acc(k * h) - acc(-k * h)) / (2.0 * k * h) for k in (1, 2))
        return (4.0 * d1 - d2) / 3.0

    def sample(self, phi: np.ndarray, derivatives: bool = False) -> dict:
        """θ_N(φ) − θ_N(0) [rad, continuous], θ_N'/φ' and the largest loop residual, along an
        increasing sweep of φ [rad] starting at 0 (continued from point to point); with
        ``derivatives`` also ``acceleration`` d²θ_N/dφ², ``jerk`` d³θ_N/dφ³ and its
        ``jerk_step`` [rad]."""
        q = np.zeros(self.model.nq)
        theta, ratio, acceleration, jerk, worst = [], [], [], [], 0.0
        for value in phi:
            q, residual = self.close(float(value), q)
            angle, r = self.output_angle_and_ratio(q)
            theta.append(angle)
            ratio.append(r)
            if derivatives:
                acceleration.append(self.output_acceleration(q))
                jerk.append(self.output_jerk(float(value), q))
            worst = max(worst, residual)
        out = {"theta": np.unwrap(np.array(theta)), "ratio": np.array(ratio), "residual": worst}
        if derivatives:
            out.update(acceleration=np.array(acceleration), jerk=np.array(jerk),
                       jerk_step=JERK_STEP)
        return out
