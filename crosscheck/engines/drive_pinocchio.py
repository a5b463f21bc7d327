"""Turning drive (issue 13) rebuilt in Pinocchio: a kinematic tree closed at the output bearing.

Frame and angles as in drive_exudyn (REFERENCE.md §2/§6): X along the input shaft, cross
centre at the origin, output axis u = R_y(−β) e_x, φ₁ = 0 with pin 1 (Z) in the bend plane.

Tree, every joint at the origin:  universe —RX (q0 = φ₁)→ input yoke —RZ (pin 1, q1)→ cross
—RY (pin 2, q2)→ load. The load carries the axial inertia J (transverse J/2, which does not
enter); input yoke and cross are massless unless ``input_inertia`` is given (then each gets
it, the cross isotropically, as in the exudyn model). The bearing closes the loop with
g(q) = [y_load · u, z_load · u] = 0 (two equations; its positional part would repeat the
tree's fixed centre). The driver is not a body: it is the prescribed angle Ωt at the far end
of the shaft, whose torque −(k x + c ẋ), x = φ₁ − Ωt, acts on q0.
A second joint (``beta2``, ``phase``) continues the tree from the intermediate shaft (see
:class:`Drive`) and adds its bearing's two closure equations.

Forward dynamics by coordinate partitioning, not Baumgarte: at each evaluation Newton solves
g = 0 for q1… given φ₁ (to 1e-15), the null vector N of G = ∂g/∂q with N₀ = 1 gives
q̇ = φ̇₁ N, and projecting M q̈ + h = τ + Gᵀλ on N (Nᵀ Gᵀ = 0) gives the one equation

    (Nᵀ M N) φ̈₁ = Nᵀ τ − Nᵀ rnea(q, q̇, q̈ₚ),   q̈ₚ = (0, −G_r⁻¹ γ),

γ the velocity-product part of g̈ (Pinocchio's frame acceleration at q̈ = 0), G_r the columns
of G for q1…. M and h come from ``crba`` / ``rnea``; M may be singular (massless bodies),
only Nᵀ M N = J g² + … > 0 is needed. The state (φ₁, φ̇₁) is integrated by classical RK4
with a fixed step (π/Ω)/steps_per_period; the closure holds exactly at every sample.
"""
from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from crosscheck.engines import floquet
from crosscheck.engines.loop_closure import close_loop

FD_STEP = 1e-5  # central-difference steps of the monodromy: 1e-5 rad and 1e-5 ω_n rad/s
SPAN = 0.5  # [m] intermediate shaft, cross centre to cross centre (does not enter)
SHOOT_TOLERANCE = 1e-12  # [rad] periodicity defect at which shooting stops


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b of two 3-vectors (numpy.cross costs ten times more and dominated the run time)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


class Drive:
    """The Pinocchio model of the drive (one joint, or two with ``beta2``) and its closure.

    Parameters as :func:`simulate`. Two joints: the tree goes on from the intermediate shaft
    (the first joint's output) through a placement SE3(R_x(phase − π/2), SPAN e_x) — its z
    axis is pin 3, pin 2's direction turned by ``phase`` about the intermediate axis — to
    RZ (pin 3), cross 2, RY (pin 4) and the load; the intermediate shaft's bearing adds the
    closure [y · u₁, z · u₁] = 0, the load's uses u₂ = R_y(β₂ − β) e_x (β₂ = β: output
    parallel to the input). Holds the last closed configuration ``q`` and its null vector
    N: the next Newton start is q + N Δφ₁, so evaluations along a trajectory converge in
    one or two iterations.
    """

    def __init__(self, J: float, beta: float, input_inertia: float = 0.0,
                 beta2: float | None = None, phase: float = 0.0):
        model = pin.Model()
        model.gravity = pin.Motion.Zero()
        small = pin.Inertia(0.0, np.zeros(3), input_inertia * np.eye(3))
        load = pin.Inertia(0.0, np.zeros(3), np.diag([J, 0.5 * J, 0.5 * J]))
        bends = [(pin.SE3.Identity(), -beta)]
        if beta2 is not None:
            bends.append((pin.SE3(pin.exp3(np.array([phase - 0.5 * math.pi, 0.0, 0.0])),
                                  np.array([SPAN, 0.0, 0.0])), beta2 - beta))
        joint = model.addJoint(0, pin.JointModelRX(), pin.SE3.Identity(), "input")
        model.appendBodyToJoint(joint, small, pin.SE3.Identity())
        self.closures = []  # (frame id, bearing axis u in world axes)
        for n, (placement, tilt) in enumerate(bends):
            joint = model.addJoint(joint, pin.JointModelRZ(), placement, f"pin{2 * n + 1}")
            model.appendBodyToJoint(joint, small, pin.SE3.Identity())
            joint = model.addJoint(joint, pin.JointModelRY(), pin.SE3.Identity(),
                                   f"pin{2 * n + 2}")
            model.appendBodyToJoint(joint, load if n == len(bends) - 1 else small,
                                    pin.SE3.Identity())
            frame = model.addFrame(pin.Frame(f"shaft{n + 1}", joint, pin.SE3.Identity(),
                                             pin.FrameType.OP_FRAME))
            self.closures.append((frame, pin.exp3(np.array([0.0, tilt, 0.0]))[:, 0]))
        self.model, self.data = model, model.createData()
        self.load, self.u = self.closures[-1]
        guess = [0.0, 0.0, -beta]
        if beta2 is not None:
            guess += [beta2 * math.cos(phase), beta2 * math.sin(phase)]
        self.q = np.array(guess)
        self.null = np.eye(len(guess))[0]
        self.worst = 0.0  # largest closure residual accepted [-]
        self.ratio = 1.0  # load-to-input speed ratio at the last evaluation [-]

    def _closure(self, q: np.ndarray):
        """g(q) [-], G = ∂g/∂q (2m × n) and the load's angular Jacobian J_ω (3×n, world)."""
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        residual, rows = [], []
        for frame, u in self.closures:
            rotation = data.oMf[frame].rotation
            j_omega = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)[3:]
            for e in (rotation[:, 1], rotation[:, 2]):
                residual.append(e @ u)
                rows.append(_cross(e, u) @ j_omega)
        return np.array(residual), np.array(rows), j_omega

    def close(self, phi1: float):
        """Closed configuration q at φ₁ [rad], G and J_ω there (Newton from the last q)."""
        q = self.q + self.null * (phi1 - self.q[0])
        q[0] = phi1
        q, norm, (_, jacobian, j_omega) = close_loop(self._closure, q, f"phi1 = {phi1:.6g} rad")
        self.worst = max(self.worst, norm)
        self.q = q
        return q, jacobian, j_omega

    def _drift(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """γ = g̈ at q̈ = 0 [1/s²], the velocity-product part of the closure's acceleration.

        A row (e × u)·ω has the rate (e × u)·ω̇ + ((ω × e) × u)·ω; the second term is
        (ω × e)·(u × ω) = 0 on the closed loop (the shaft turns about u), so γ is
        (e × u)·ω̇ with ω̇ Pinocchio's frame acceleration at q̈ = 0.
        """
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        pin.updateFramePlacements(model, data)
        drift = []
        for frame, u in self.closures:
            rotation = data.oMf[frame].rotation
            omega_dot = pin.getFrameAcceleration(model, data, frame,
                                                 pin.LOCAL_WORLD_ALIGNED).angular
            drift += [_cross(e, u) @ omega_dot for e in (rotation[:, 1], rotation[:, 2])]
        return np.array(drift)

    def motion(self, phi1: float, phi1_dot: float):
        """q, q̇, the particular q̈ₚ, N, G and the load's J_ω at (φ₁, φ̇₁) [rad, rad/s]."""
        q, jacobian, j_omega = self.close(phi1)
        null = np.concatenate([[1.0], np.linalg.solve(jacobian[:, 1:], -jacobian[:, 0])])
        self.null = null
        v = phi1_dot * null
        a_p = np.concatenate([[0.0], np.linalg.solve(jacobian[:, 1:], -self._drift(q, v))])
        return q, v, a_p, null, jacobian, j_omega

    def acceleration(self, phi1: float, phi1_dot: float, torque: float,
                     load_torque: float) -> float:
        """φ̈₁ [rad/s²] under the torque on q0 [N m] and the resisting load torque T_L [N m]."""
        q, v, a_p, null, _, j_omega = self.motion(phi1, phi1_dot)
        mass = null @ pin.crba(self.model, self.data, q) @ null
        self.ratio = self.u @ j_omega @ null
        force = torque - load_torque * self.ratio
        return (force - null @ pin.rnea(self.model, self.data, q, v, a_p)) / mass


def simulate(J: float, k: float, c: float, beta: float, Omega: float, t_end: float,
             steps_per_period: int, x0: float = 0.0, v0: float = 0.0,
             input_inertia: float = 0.0, load_torque: float = 0.0,
             beta2: float | None = None, phase: float = 0.0) -> dict:
    """Integrate the drive by RK4 from φ₁(0) = x0, φ̇₁(0) = Ω + v0, driver at angle Ωt.

    Parameters (SI) as drive_exudyn.simulate: J [kg m²], k [N m/rad], c [N m s/rad],
    β [rad], Ω [rad/s], t_end [s], steps_per_period per π/Ω, x0 [rad], v0 [rad/s],
    input_inertia [kg m²] (default 0: massless input yoke, crosses and intermediate shaft),
    load_torque [N m], beta2 and phase [rad] for a second joint (see :class:`Drive`).
    Returns arrays over the samples (every step, t = 0 included): ``t`` [s], ``phi1`` [rad],
    ``phi1_dot``, ``phi2_dot`` (load speed along u) [rad/s], ``shaft_torque`` k x + c ẋ
    [N m], and ``closure`` (largest loop residual met, [-]).
    """
    drive = Drive(J, beta, input_inertia, beta2, phase)
    step = math.pi / Omega / steps_per_period
    steps = max(1, round(t_end / step))

    def rate(t, s):
        torque = -(k * (s[0] - Omega * t) + c * (s[1] - Omega))
        return np.array([s[1], drive.acceleration(s[0], s[1], torque, load_torque)])

    states, ratio = np.empty((steps + 1, 2)), np.empty(steps + 1)
    states[0] = (x0, Omega + v0)
    for n in range(steps):
        t, s = n * step, states[n]
        k1 = rate(t, s)
        ratio[n] = drive.ratio
        k2 = rate(t + 0.5 * step, s + 0.5 * step * k1)
        k3 = rate(t + 0.5 * step, s + 0.5 * step * k2)
        k4 = rate(t + step, s + step * k3)
        states[n + 1] = s + step / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    rate(steps * step, states[-1])
    ratio[-1] = drive.ratio
    t = step * np.arange(steps + 1)
    x, x_dot = states[:, 0] - Omega * t, states[:, 1] - Omega
    return {"t": t, "phi1": states[:, 0], "phi1_dot": states[:, 1],
            "phi2_dot": ratio * states[:, 1], "shaft_torque": k * x + c * x_dot,
            "closure": drive.worst}


def steady_response(J: float, k: float, c: float, beta: float, Omega: float,
                    steps_per_period: int, guess=(0.0, 0.0), **options) -> dict:
    """The periodic response over one period π/Ω, by shooting on the RK4 flow.

    Returns :func:`simulate`'s arrays over one period started on the orbit, plus ``state``
    (x, ẋ) [rad, rad/s] at t = 0, ``iterations``, ``defect`` [rad], and ``input_torque``
    [N m]: the torque on the input yoke about X that constrained inverse dynamics (``rnea``
    with the closure's multipliers) needs for the orbit's motion (φ̈₁ from the projected
    forward dynamics); it must equal −(k x + c ẋ), the torque the driver sends through.
    """
    units = np.array([1.0, math.sqrt(k / J)])
    orbit = floquet.shoot(floquet.period_flow(simulate, J, k, c, beta, Omega, steps_per_period,
                                                  **options), guess,
                          units, SHOOT_TOLERANCE, FD_STEP)
    run = simulate(J, k, c, beta, Omega, math.pi / Omega, steps_per_period,
                   x0=orbit["state"][0], v0=orbit["state"][1], **options)
    drive = Drive(J, beta, options.get("input_inertia", 0.0), options.get("beta2"),
                  options.get("phase", 0.0))
    load_torque = options.get("load_torque", 0.0)
    torque = []
    for t, phi1, phi1_dot in zip(run["t"], run["phi1"], run["phi1_dot"]):
        shaft = -(k * (phi1 - Omega * t) + c * (phi1_dot - Omega))
        phi1_ddot = drive.acceleration(phi1, phi1_dot, shaft, load_torque)
        torque.append(input_torque(drive, phi1, phi1_dot, phi1_ddot, load_torque))
    return run | orbit | {"input_torque": np.array(torque)}


def input_torque(drive: Drive, phi1: float, phi1_dot: float, phi1_ddot: float,
                 load_torque: float = 0.0) -> float:
    """Constrained inverse dynamics: the torque on q0 [N m] for (φ₁, φ̇₁, φ̈₁) [rad, /s, /s²].

    q̈ = φ̈₁ N + q̈ₚ; τ_tree = rnea(q, q̇, q̈) − Q (Q: the load torque's generalised force) must
    equal (τ₀, 0, …) + Gᵀλ, so rows 1… give λ and row 0 then τ₀.
    """
    q, v, a_p, null, jacobian, j_omega = drive.motion(phi1, phi1_dot)
    tree = (pin.rnea(drive.model, drive.data, q, v, phi1_ddot * null + a_p)
            + load_torque * (j_omega.T @ drive.u))
    multipliers = np.linalg.solve(jacobian[:, 1:].T, tree[1:])
    return float(tree[0] - jacobian[:, 0] @ multipliers)


def perturbation_growth(J: float, k: float, c: float, beta: float, Omega: float,
                        steps_per_period: int, state=None, **options) -> dict:
    """Floquet multipliers from central differences of the one-period RK4 flow.

    About ``state`` (x, ẋ) (default: the orbit found by shooting). Returns ``monodromy``
    (2×2, of s = (x, ẋ)), ``multipliers`` (complex μ), ``growth`` = max |μ| per period π/Ω,
    and ``state``.
    """
    flow = floquet.period_flow(simulate, J, k, c, beta, Omega, steps_per_period, **options)
    return floquet.growth(flow, math.sqrt(k / J), state, SHOOT_TOLERANCE, FD_STEP)
