"""Drive-line description, its checked inputs and its exact equations of motion.

Two angles: θ_d of the driver and φ of the shaft's output end, which is the chain input
(zero of φ: the first joint's input yoke in its bend plane). The driver either turns at a
constant speed Ω (``driver_inertia=None``, the classic drive) or is a rigid inertia J_d
under a constant torque T_d. The shaft (k, c) joins θ_d to φ; the chain (``chain.py``)
turns φ into the load angle θ_L = F(φ), G = F′; the load is a rigid inertia J_L under a
constant resisting torque T_L. Lagrange with T = ½ J_d θ̇_d² + ½ J_L G² φ̇²,
V = ½ k (φ − θ_d)², R = ½ c (φ̇ − θ̇_d)²:

    J_d θ̈_d = T_d + k (φ − θ_d) + c (φ̇ − θ̇_d)
    J_L G² φ̈ + J_L G G′ φ̇² = −k (φ − θ_d) − c (φ̇ − θ̇_d) − T_L G

The three layouts of issue 13: (a) constant-speed driver → shaft → joints → load;
(b) two free inertias (T_d = T_L = 0); (c) driver inertia under a constant torque.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from ujfe.drive.chain import JointChain
from ujfe.errors import InputError


def positive(name: str, value, allow_zero: bool = False) -> float:
    """``value`` as a finite float > 0 (≥ 0 with ``allow_zero``), else InputError."""
    what = "a finite number >= 0" if allow_zero else "a finite number > 0"
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, str)):
        raise InputError(f"{name}: {what}, got {value!r}")
    try:
        number = float(value)
    except ValueError:
        raise InputError(f"{name}: {what}, got {value!r}") from None
    if not math.isfinite(number) or number < 0.0 or (number == 0.0 and not allow_zero):
        raise InputError(f"{name}: {what}, got {value}")
    return number


def bend_angle(name: str, degrees) -> float:
    """A bend angle given in degrees as rad, checked to lie in [0, 90)."""
    beta = positive(name, degrees, allow_zero=True)
    if beta >= 90.0:
        raise InputError(f"{name}: a bend angle in [0, 90) degrees, got {degrees}")
    return math.radians(beta)


@dataclass(frozen=True)
class Drive:
    """A drive line (module doc). SI: J [kg m²], k [N m/rad], c [N m s/rad], T [N m].

    ``chain`` carries the joints' bend angles and phases [rad]; ``driver_inertia=None`` is
    a driver at constant speed.
    """
    load_inertia: float
    stiffness: float
    chain: JointChain
    damping: float = 0.0
    driver_inertia: float | None = None
    driver_torque: float = 0.0
    load_torque: float = 0.0
    source: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        positive("J", self.load_inertia)
        positive("k", self.stiffness)
        positive("c", self.damping, allow_zero=True)
        if self.driver_inertia is not None:
            positive("J_driver", self.driver_inertia)

    @property
    def reduced_inertia(self) -> float:
        """J_L for a constant-speed driver, else J_d J_L / (J_d + J_L) [kg m²] (β = 0)."""
        if self.driver_inertia is None:
            return self.load_inertia
        return self.driver_inertia * self.load_inertia / (self.driver_inertia + self.load_inertia)

    @property
    def omega_n(self) -> float:
        """Torsional natural frequency at β = 0 [rad/s]."""
        return math.sqrt(self.stiffness / self.reduced_inertia)

    @property
    def zeta(self) -> float:
        """Damping ratio c / (2 √(k J)) [-], J the reduced inertia."""
        return self.damping / (2.0 * math.sqrt(self.stiffness * self.reduced_inertia))

    def speed_ratio(self, speed) -> float:
        """r = Ω/ω_n [-] for a driver speed Ω [rad/s] (> 0)."""
        return positive("speed", speed) / self.omega_n

    def accelerations(self, theta_d, phi, rate_d, rate_phi, driver_speed=None):
        """(θ̈_d, φ̈) [rad/s²] from the equations of motion (module doc)."""
        G, G1, _ = self.chain.ratio(phi)
        shaft = self.stiffness * (phi - theta_d) + self.damping * (rate_phi - rate_d)
        phi_acc = -(self.load_inertia * G * G1 * rate_phi**2 + shaft + self.load_torque * G) / (
            self.load_inertia * G * G)
        if self.driver_inertia is None:
            return 0.0, phi_acc
        return (self.driver_torque + shaft) / self.driver_inertia, phi_acc

    def driving_torque(self, phi, rate, acc):
        """Inverse dynamics of chain and load: the torque [N m] about the chain input that
        moves it at angle φ [rad], speed φ̇ [rad/s], acceleration φ̈ [rad/s²],
        J_L G² φ̈ + J_L G G′ φ̇² + T_L G (equal to −(k x + c ẋ) on a solution)."""
        G, G1, _ = self.chain.ratio(phi)
        return self.load_inertia * G * (G * acc + G1 * rate**2) + self.load_torque * G

    def simulate(self, t, speed, twist=0.0, twist_rate=0.0) -> dict:
        """Time response [s, rad, rad/s] from φ = θ_d + twist, both turning at ``speed`` [rad/s].

        A constant-speed driver keeps θ_d = Ω t. Returns arrays t, theta_driver, phi,
        phi_rate (φ̇ [rad/s]), load_angle, load_speed (dθ_L/dt = G φ̇ [rad/s]), twist,
        shaft_torque [N m].
        Integrated by scipy's DOP853 to rtol 1e-10.
        """
        speed = positive("speed", speed)
        t = np.asarray(t, dtype=float)

        def rhs(time, y):
            theta_d, phi, rate_d, rate_phi = y
            if self.driver_inertia is None:
                theta_d, rate_d = speed * time, speed
            acc_d, acc_phi = self.accelerations(theta_d, phi, rate_d, rate_phi)
            return [rate_d, rate_phi, acc_d, acc_phi]

        sol = solve_ivp(rhs, (t[0], t[-1]), [0.0, twist, speed, speed + twist_rate],
                        t_eval=t, method="DOP853", rtol=1e-10, atol=1e-12)
        theta_d = speed * t if self.driver_inertia is None else sol.y[0]
        rate_d = speed if self.driver_inertia is None else sol.y[2]
        x = sol.y[1] - theta_d
        return {"t": t, "theta_driver": theta_d, "phi": sol.y[1], "phi_rate": sol.y[3],
                "load_angle": self.chain.output_angle(sol.y[1]),
                "load_speed": self.chain.ratio(sol.y[1])[0] * sol.y[3], "twist": x,
                "shaft_torque": self.stiffness * x + self.damping * (sol.y[3] - rate_d)}


def frozen_frequency(stiffness, driver_inertia, load_inertia, g) -> np.ndarray:
    """Two-inertia torsional frequency [rad/s] with the chain frozen at ratio g:
    ω² = k (1/J_d + 1/(g² J_L)) (the load's inertia seen at the shaft is g² J_L)."""
    return np.sqrt(stiffness * (1.0 / driver_inertia + 1.0 / (np.asarray(g) ** 2 * load_inertia)))
