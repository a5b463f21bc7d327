"""The two-node 3D beam element, batched over elements.

Local DOF order per node: ``ux uy uz rx ry rz`` (x along the element from its first to its
second node, y and z the section axes), so element vectors have 12 entries. Bending in the
local xy plane uses (uy, rz) with rz = duy/dx; bending in the xz plane uses (uz, ry) with
ry = −duz/dx, hence the sign pattern ``XZ_SIGNS``.

Stiffness and consistent mass follow Przemieniecki, *Theory of Matrix Structural Analysis*
(1968), §5.6 and §11.5: shear deformation through φ = 12 E I / (κ G A L²) in each bending
plane, consistent translational and rotary (bending) inertia consistent with that shear
model, torsional (polar) inertia ρ (Iy + Iz) L. φ = 0 gives the Euler–Bernoulli element of
the study.
"""
from __future__ import annotations

import numpy as np

BEAM_THEORIES = ("timoshenko", "euler-bernoulli")

AXIAL = np.array([0, 6])
TORSION = np.array([3, 9])
BENDING_XY = np.array([1, 5, 7, 11])   # uy1 rz1 uy2 rz2
BENDING_XZ = np.array([2, 4, 8, 10])   # uz1 ry1 uz2 ry2
XZ_SIGNS = np.array([1.0, -1.0, 1.0, -1.0])


def _two_node(c: np.ndarray, pattern: np.ndarray) -> np.ndarray:
    """Batch of 2×2 matrices c[e] · pattern."""
    return c[:, None, None] * pattern


def _bending_stiffness(EI: np.ndarray, L: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """(n, 4, 4) stiffness of one bending plane, DOF (v1, θ1, v2, θ2), θ = dv/dx."""
    c = EI / ((1.0 + phi) * L**3)
    z = np.zeros_like(L)
    k = np.array([
        [12 + z, 6 * L, -12 + z, 6 * L],
        [6 * L, (4 + phi) * L**2, -6 * L, (2 - phi) * L**2],
        [-12 + z, -6 * L, 12 + z, -6 * L],
        [6 * L, (2 - phi) * L**2, -6 * L, (4 + phi) * L**2],
    ])
    return c[:, None, None] * np.moveaxis(k, -1, 0)


def _bending_mass(rhoA: np.ndarray, rhoI: np.ndarray, L: np.ndarray,
                  phi: np.ndarray) -> np.ndarray:
    """(n, 4, 4) consistent mass of one bending plane: translational plus rotary inertia."""
    p, p2 = phi, phi**2
    t11 = 13 / 35 + 7 * p / 10 + p2 / 3
    t12 = (11 / 210 + 11 * p / 120 + p2 / 24) * L
    t13 = 9 / 70 + 3 * p / 10 + p2 / 6
    t14 = (13 / 420 + 3 * p / 40 + p2 / 24) * L
    t22 = (1 / 105 + p / 60 + p2 / 120) * L**2
    t24 = (1 / 140 + p / 60 + p2 / 120) * L**2
    trans = np.array([
        [t11, t12, t13, -t14],
        [t12, t22, t14, -t24],
        [t13, t14, t11, -t12],
        [-t14, -t24, -t12, t22],
    ])
    r11 = 6 / 5 + 0 * L
    r12 = (1 / 10 - p / 2) * L
    r22 = (2 / 15 + p / 6 + p2 / 3) * L**2
    r24 = (-1 / 30 - p / 6 + p2 / 6) * L**2
    rot = np.array([
        [r11, r12, -r11, r12],
        [r12, r22, -r12, r24],
        [-r11, -r12, r11, -r12],
        [r12, r24, -r12, r22],
    ])
    scale = 1.0 / (1.0 + phi) ** 2
    return (np.moveaxis(trans, -1, 0) * (rhoA * L * scale)[:, None, None]
            + np.moveaxis(rot, -1, 0) * (rhoI / L * scale)[:, None, None])


def local_matrices(L, E, G, rho, A, Iy, Iz, J, kappa_y, kappa_z,
                   beam: str = "timoshenko",
                   rotary_inertia: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Local stiffness and consistent mass, each (n, 12, 12), for n elements.

    All arguments are arrays of shape (n,) in SI units: length L [m], moduli E, G [Pa],
    density rho [kg/m³], area A [m²], second moments Iy, Iz about local y, z [m⁴], torsion
    constant J [m⁴], shear coefficients kappa_y, kappa_z. ``beam`` selects the theory; both
    keep the rotary inertia of bending, as the study's mass matrix does, unless
    ``rotary_inertia`` is False (the classical Euler–Bernoulli beam of textbook formulas).
    """
    if beam not in BEAM_THEORIES:
        raise ValueError(f"beam: one of {', '.join(BEAM_THEORIES)}, got {beam!r}")
    L, E, G, rho, A, Iy, Iz, J = map(np.asarray, (L, E, G, rho, A, Iy, Iz, J))
    n = L.shape[0]
    if beam == "timoshenko":
        phi_y = 12.0 * E * Iz / (np.asarray(kappa_y) * G * A * L**2)   # shear along y: xy plane
        phi_z = 12.0 * E * Iy / (np.asarray(kappa_z) * G * A * L**2)   # shear along z: xz plane
    else:
        phi_y = phi_z = np.zeros(n)
    pair = np.array([[1.0, -1.0], [-1.0, 1.0]])
    consistent_pair = np.array([[2.0, 1.0], [1.0, 2.0]]) / 6.0
    K = np.zeros((n, 12, 12))
    M = np.zeros((n, 12, 12))
    K[:, AXIAL[:, None], AXIAL] = _two_node(E * A / L, pair)
    K[:, TORSION[:, None], TORSION] = _two_node(G * J / L, pair)
    M[:, AXIAL[:, None], AXIAL] = _two_node(rho * A * L, consistent_pair)
    M[:, TORSION[:, None], TORSION] = _two_node(rho * (Iy + Iz) * L, consistent_pair)
    sign = np.outer(XZ_SIGNS, XZ_SIGNS)
    K[:, BENDING_XY[:, None], BENDING_XY] = _bending_stiffness(E * Iz, L, phi_y)
    K[:, BENDING_XZ[:, None], BENDING_XZ] = _bending_stiffness(E * Iy, L, phi_z) * sign
    rotary = 1.0 if rotary_inertia else 0.0
    M[:, BENDING_XY[:, None], BENDING_XY] = _bending_mass(rho * A, rotary * rho * Iz, L, phi_y)
    M[:, BENDING_XZ[:, None], BENDING_XZ] = _bending_mass(rho * A, rotary * rho * Iy, L, phi_z) * sign
    return K, M


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b over the last axis of 3-vectors (np.cross costs ~40 µs a call at this size)."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def local_frames(x0: np.ndarray, x1: np.ndarray, orientation: np.ndarray) -> np.ndarray:
    """(n, 3, 3) element frames: rows are local x, y, z in global coordinates.

    x runs from ``x0`` to ``x1`` (each (n, 3), m); y is the section-orientation vector
    ``orientation`` (n, 3) made normal to x; z = x × y. Raises ValueError for a zero-length
    element or an orientation vector parallel to its element.
    """
    axis = x1 - x0
    length = np.linalg.norm(axis, axis=1)
    if np.any(length <= 0.0):
        raise ValueError("element length: must be positive, got a zero-length element")
    ex = axis / length[:, None]
    y = orientation - np.sum(orientation * ex, axis=1)[:, None] * ex
    ny = np.linalg.norm(y, axis=1)
    if np.any(ny <= 1e-9 * np.linalg.norm(orientation, axis=1)):
        raise ValueError("orientation: must not be parallel to its element")
    ey = y / ny[:, None]
    ez = cross(ex, ey)
    return np.stack([ex, ey, ez], axis=1)


def to_global(matrices: np.ndarray, frames: np.ndarray) -> np.ndarray:
    """Λᵀ k Λ for each element: (n, 12, 12) local matrices to the global frame.

    Λ = blockdiag(R, R, R, R) with R = ``frames[e]`` (local = R · global).
    """
    n = matrices.shape[0]
    big = np.zeros((n, 12, 12))
    for block in range(4):
        big[:, 3 * block:3 * block + 3, 3 * block:3 * block + 3] = frames
    return np.swapaxes(big, 1, 2) @ matrices @ big
