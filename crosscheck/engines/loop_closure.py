"""Newton closure of a kinematic loop: the joint angles that close it at a given input angle.

The Pinocchio rebuilds (``kinematics_pinocchio``, ``drive_pinocchio``, ``driveline_pinocchio``)
open each loop into a tree and close it again with equations g(q) = 0 in direction cosines,
so ~1e-16 is the floating-point floor and a handful of Newton steps from the previous input
angle reach it.
"""
from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

TOLERANCE = 1e-15       # Newton stops at this residual max-norm, or where round-off stops it
ACCEPT = 1e-13          # improving; above this the loop did not close
MAX_ITERATIONS = 30


def close_loop(closure: Callable[[np.ndarray], tuple], q: np.ndarray,
               where: str) -> tuple[np.ndarray, float, tuple]:
    """Newton on ``q[1:]`` with the input angle ``q[0]`` held, ``closure(q)`` returning
    (g, dg/dq, …). Returns q (updated in place), the residual max-norm and ``closure``'s output
    at that q; RuntimeError naming ``where`` (e.g. ``"psi = 0.5 rad"``) above ``ACCEPT``."""
    previous = math.inf
    for _ in range(MAX_ITERATIONS):
        out = closure(q)
        norm = float(np.max(np.abs(out[0])))
        if norm <= TOLERANCE or norm >= previous:
            break
        previous = norm
        q[1:] -= np.linalg.solve(out[1][:, 1:], out[0])
    else:                       # out of iterations: judge the q of the last step
        out = closure(q)
        norm = float(np.max(np.abs(out[0])))
    if norm > ACCEPT:
        raise RuntimeError(f"loop closure did not converge at {where} (residual {norm:.3g})")
    return q, norm, out
