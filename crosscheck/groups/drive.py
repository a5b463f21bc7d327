"""Check group ``drive``: the turning drive (ujfe.drive) against exudyn, Pinocchio and closed forms.

Classic drive of REFERENCE.md §6 (driver at constant speed Ω → shaft k, c → one Hooke's joint
at bend β → load J), J = 2 kg m², k = 200 N m/rad (ω_n = 10 rad/s), φ₁ = 0 with the input yoke
in the bend plane. Rows (value = ujfe, expected = the reference):

- ``drive.beta<B>.r<R>.{pinocchio,exudyn}.growth``: the largest Floquet multiplier |μ| of
  ujfe's monodromy about its periodic orbit against the engine's per-period growth of a small
  perturbation (central differences of its own one-period flow), at three points inside the
  principal band (ζ = 0, ≥ 1 % in r from its edges, where |μ| is steep) and two outside
  (ζ = 0.02: decay); ``drive.beta<B>.{pinocchio,exudyn}.classification``: points whose
  side of |μ| = 1 differs from ujfe's band (0 to pass).
- ``drive.response.{pinocchio,exudyn}.{load_speed,shaft_torque,state}``: the steady response
  over one revolution (β = 20°, r = 0.8, ζ = 0.05).
- ``drive.loads.exudyn.{input_couple,output_couple,output_torque}``: exudyn's joint reaction
  moments against ujfe.drive.loads (secondary couples, T₂ = T₁/g) at the engine's own T₁.
- ``drive.inverse_dynamics.pinocchio``: Pinocchio's constrained inverse dynamics (rnea with
  the loop's multipliers) against ujfe's J G² φ̈ + J G G′ φ̇² on ujfe's orbit.
- ``drive.closed.*``: small-angle principal band (observed order of its error), the frozen
  two-inertia frequency, no band at β = 0, output-torque extremes.

Tolerances are the engines' measured step convergence (docs/drive-references.md); each row's
detail names the step counts and the change on halving the step (engine and ujfe).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from crosscheck.core.group import GroupOptions, GroupResult, with_units
from crosscheck.core.records import gate
from crosscheck.core.registry import Group
from crosscheck.engines import drive_exudyn, drive_pinocchio
from ujfe.drive import (
    Drive,
    JointChain,
    cross_moment,
    frozen_frequency,
    output_torque,
    output_torque_extremes,
    principal_band_estimate,
    refine_edges,
    secondary_couples,
    stability_chart,
    steady_state,
    unstable_bands,
)
from ujfe.drive.floquet import DEFAULT_STEPS
from ujfe.drive.plots import ZERO_NOTE

NAME = "drive"
J, K = 2.0, 200.0                          # kg m², N m/rad: ω_n = 10 rad/s
OMEGA_N = math.sqrt(K / J)
BETAS_DEG = (15.0, 20.0)
INSIDE_POINTS = 3                          # spot points across the principal band
EDGE_CLEARANCE = 0.01                      # relative in r: |μ| is a square root at an edge
OUTSIDE = ((0.9, 0.02), (1.1, 0.02))       # (r, ζ) outside the band, damped: decay
PIN_STEPS, EXU_STEPS = 40, 200             # steps per period π/Ω (docs/drive-references.md)
PIN_GROWTH_TOL, EXU_GROWTH_TOL = 1e-5, 1e-3     # |μ| abs at those steps (measured there)
RESPONSE = (20.0, 0.8, 0.05)               # β [deg], r, ζ of the steady response
PIN_RESPONSE_TOL = 1e-5                    # rel. to the largest value, Pinocchio at 40 steps
EXU_SPEED_TOL, EXU_TORQUE_TOL = 2e-4, 1e-3  # rel., exudyn at 200 steps
PIN_STATE_TOL = 1e-6                       # rad: orbit (x, ẋ/ω_n) at t = 0
LOADS = (20.0, 0.3, 50.0, 400)             # β [deg], r, T_L [N m], exudyn steps per period
LOADS_TOL = 1e-5                           # of the largest |T₁| (measured 1.3e-7 at 400 steps)
INVERSE_TOL = 1e-10                        # rel. to the largest |τ|: both exact, round-off
SMALL_BETAS_DEG = (4.0, 8.0, 16.0)
ORDER_TOL = 0.3                            # observed order of the small-angle error, vs 4
FROZEN = (1.0, 2.0, 200.0)                 # J_d, J_L [kg m²], k [N m/rad]
FROZEN_TOL = 1e-8                          # rel.: central differences, h = 1e-6 rad
EXACT_TOL = 1e-12

CHECKS = [
    ("drive.betaB.rR.pinocchio.growth", f"max |μ| vs Pinocchio FD monodromy, {PIN_STEPS} steps, "
     f"{PIN_GROWTH_TOL:g} abs"),
    ("drive.betaB.rR.exudyn.growth", f"max |μ| vs exudyn FD monodromy, {EXU_STEPS} steps, "
     f"{EXU_GROWTH_TOL:g} abs"),
    ("drive.betaB.{pinocchio,exudyn}.classification", "growth > 1 inside the band, < 1 outside"),
    ("drive.response.{pinocchio,exudyn}.{load_speed,shaft_torque}",
     "steady response over a revolution, rel. to the largest value"),
    ("drive.response.pinocchio.state", f"periodic orbit (x, ẋ/ω_n) at t = 0, {PIN_STATE_TOL:g} rad"),
    ("drive.loads.exudyn.{input_couple,output_couple,output_torque}",
     f"joint reaction moments vs secondary couples and T₁/g, {LOADS_TOL:g} of max |T₁|"),
    ("drive.inverse_dynamics.pinocchio", f"driving torque, rnea vs J G² φ̈ + J G G′ φ̇², {INVERSE_TOL:g}"),
    ("drive.closed.small_angle.order_{low,high}", f"error of r = 1 ∓ β²/4 shrinks as β⁴, ±{ORDER_TOL}"),
    ("drive.closed.frozen.phiP", f"ω² = k (1/J1 + 1/(g² J2)) from ujfe's equations, {FROZEN_TOL:g}"),
    ("drive.closed.beta0.{bands,modulus}", "β = 0: no band, |μ| = 1"),
    ("drive.closed.output_torque.{min,max}", "T₁ cos β and T₁ / cos β, 1e-12"),
]


def _tag(value: float) -> str:
    return f"{value:g}".replace(".", "p")


def spot_points(band_low: float, band_high: float, quick: bool) -> list[tuple[float, float, bool]]:
    """(r, ζ, inside) spot points: ``INSIDE_POINTS`` evenly across the principal band (ζ = 0)
    between ``EDGE_CLEARANCE`` r inside each edge (none if the band is narrower), and two
    outside it (damped); one of each when ``quick``."""
    low, high = band_low / (1.0 - EDGE_CLEARANCE), band_high / (1.0 + EDGE_CLEARANCE)
    inside = ([] if high < low else
              [0.5 * (low + high)] if quick else list(np.linspace(low, high, INSIDE_POINTS)))
    return [(float(r), 0.0, True) for r in inside] + [
        (r, z, False) for r, z in (OUTSIDE[:1] if quick else OUTSIDE)]


def _growth(engine, steps: int, beta: float, r: float, zeta: float) -> float:
    c = 2.0 * zeta * math.sqrt(K * J)
    return engine.perturbation_growth(J, K, c, beta, r * OMEGA_N, steps)["growth"]


def floquet_rows(result: GroupResult, quick: bool) -> tuple[list[dict], list[dict]]:
    """Multipliers at the spot points: ujfe against Pinocchio and exudyn, per bend angle;
    returns the spot points and ujfe's principal band edges, rows for the report's tables."""
    spots, edges = [], []
    for deg in BETAS_DEG[-1:] if quick else BETAS_DEG:
        beta, chain = math.radians(deg), JointChain.single(math.radians(deg))
        band = unstable_bands(chain, 0.0, 0.9, 1.1, scan=201)[0]
        for side in ("r_low", "r_high"):
            result.native[f"{NAME}.beta{_tag(deg)}.principal.{side}"] = getattr(band, side)
            edges.append({"beta_deg": deg, "edge": side, "r": getattr(band, side)})
        points = spot_points(band.r_low, band.r_high, quick)
        r = np.array([p[0] for p in points])
        zeta = np.array([p[1] for p in points])
        native = steady_state(chain, r, zeta).max_modulus
        fine = steady_state(chain, r, zeta, steps=2 * DEFAULT_STEPS).max_modulus
        wrong = {"pinocchio": 0, "exudyn": 0}
        for (ri, zi, inside), mu, mu_fine in zip(points, native, fine):
            point = f"{NAME}.beta{_tag(deg)}.r{_tag(round(ri, 4))}"
            result.native[f"{point}.max_modulus"] = float(mu)
            row = {"beta_deg": deg, "r": ri, "zeta": zi, "inside_band": inside, "ujfe": mu}
            for engine, module, steps, tol in (("pinocchio", drive_pinocchio, PIN_STEPS, PIN_GROWTH_TOL),
                                               ("exudyn", drive_exudyn, EXU_STEPS, EXU_GROWTH_TOL)):
                g, g_half = (_growth(module, n, beta, ri, zi) for n in (steps, steps // 2))
                result.checks.append(gate(
                    f"{point}.{engine}.growth", NAME, "largest Floquet multiplier |μ| [-]", engine,
                    mu, g, tol, "abs",
                    f"ζ = {zi:g}; {engine} {steps} steps/period (change from {steps // 2}: "
                    f"{abs(g - g_half):.1e}); ujfe RK4 {DEFAULT_STEPS} steps/period (change to "
                    f"{2 * DEFAULT_STEPS}: {abs(mu_fine - mu):.1e})"))
                wrong[engine] += (g > 1.0) != inside
                row[engine] = g
            spots.append(row)
        for engine, count in wrong.items():
            result.checks.append(gate(
                f"{NAME}.beta{_tag(deg)}.{engine}.classification", NAME,
                "spot points on the wrong side of |μ| = 1 [-]", engine, count, 0, 0, "abs",
                f"{sum(p[2] for p in points)} inside ujfe's band ({band.r_low:.6f} … "
                f"{band.r_high:.6f}, ζ = 0), {sum(not p[2] for p in points)} outside (ζ = 0.02)"))
    return spots, edges


def _revolution(module, steps: int, beta: float, speed: float, c: float) -> dict:
    """The engine's orbit by shooting, then one revolution (two periods) from it."""
    orbit = module.steady_response(J, K, c, beta, speed, steps)
    run = module.simulate(J, K, c, beta, speed, 2.0 * math.pi / speed, steps,
                          x0=orbit["state"][0], v0=orbit["state"][1])
    return run | {"state": orbit["state"], "orbit": orbit}


def response_rows(result: GroupResult) -> dict:
    """Steady response over a revolution, and Pinocchio's inverse dynamics on ujfe's orbit."""
    deg, r, zeta = RESPONSE
    beta, speed = math.radians(deg), r * OMEGA_N
    c = 2.0 * zeta * math.sqrt(K * J)
    chain = JointChain.single(beta)
    drive = Drive(J, K, chain, damping=c)
    orbit = steady_state(chain, np.array([r]), zeta)
    x0, v0 = float(orbit.x0[0]), float(orbit.v0[0]) * speed       # v0: dx/dτ → ẋ [rad/s]
    result.native[f"{NAME}.response.x0"] = x0
    result.native[f"{NAME}.response.xdot0"] = v0
    curves = {}
    for engine, module, steps, tols in (
            ("pinocchio", drive_pinocchio, PIN_STEPS, (PIN_RESPONSE_TOL, PIN_RESPONSE_TOL)),
            ("exudyn", drive_exudyn, EXU_STEPS, (EXU_SPEED_TOL, EXU_TORQUE_TOL))):
        run = _revolution(module, steps, beta, speed, c)
        native = drive.simulate(run["t"], speed, x0, v0)
        for name, ours, theirs, tol in (("load_speed", native["load_speed"], run["phi2_dot"], tols[0]),
                                        ("shaft_torque", native["shaft_torque"], run["shaft_torque"],
                                         tols[1])):
            scale = float(np.max(np.abs(theirs)))
            worst = float(np.max(np.abs(ours - theirs)) / scale)
            result.checks.append(gate(
                f"{NAME}.response.{engine}.{name}", NAME, f"{name} over a revolution, max error / "
                "max |value| [-]", engine, worst, 0.0, tol, "abs",
                f"β = {deg:g}°, r = {r:g}, ζ = {zeta:g}; {engine} {steps} steps/period, ujfe orbit "
                f"RK4 {DEFAULT_STEPS} steps, simulated by DOP853 rtol 1e-10", error=worst))
            curves[(engine, name)] = (run["t"] * speed, ours, theirs)
        if engine == "pinocchio":
            state = run["state"]
            defect = max(abs(state[0] - x0), abs(state[1] - v0) / OMEGA_N)
            result.checks.append(gate(
                f"{NAME}.response.pinocchio.state", NAME, "periodic orbit (x, ẋ/ω_n) at t = 0 [rad]",
                engine, defect, 0.0, PIN_STATE_TOL, "abs",
                f"x0 = {x0:.9f} rad, ẋ0 = {v0:.9f} rad/s; Pinocchio shooting to 1e-12 rad",
                error=defect))
            # the same motion through both models' inverse dynamics
            rate = native["phi_rate"]
            acc = drive.accelerations(speed * run["t"], native["phi"], speed, rate)[1]
            ours = drive.driving_torque(native["phi"], rate, acc)
            pin = drive_pinocchio.Drive(J, beta)
            theirs = np.array([drive_pinocchio.input_torque(pin, p, w, a)
                               for p, w, a in zip(native["phi"], rate, acc)])
            worst = float(np.max(np.abs(ours - theirs)) / np.max(np.abs(theirs)))
            result.checks.append(gate(
                f"{NAME}.inverse_dynamics.pinocchio", NAME, "driving torque, max error / max |τ| [-]",
                engine, worst, 0.0, INVERSE_TOL, "abs",
                f"{len(ours)} states of ujfe's orbit (β = {deg:g}°, r = {r:g}); both exact",
                error=worst))
    return curves


def loads_rows(result: GroupResult) -> None:
    """exudyn's joint reaction moments against ujfe's quasi-static loads at exudyn's T₁."""
    deg, r, load, steps = LOADS
    beta, speed = math.radians(deg), r * OMEGA_N
    run = drive_exudyn.simulate(J, K, 2.0 * 0.05 * math.sqrt(K * J), beta, speed,
                                2.0 * math.pi / speed, steps, load_torque=load)
    a1, u = np.array([1.0, 0.0, 0.0]), np.array([math.cos(beta), 0.0, math.sin(beta)])
    m_in, m_out = run["moment_input"], -run["moment_output"]   # the cross's moment, both sides
    t1 = m_in @ a1
    bend_in = np.linalg.norm(m_in - np.outer(t1, a1), axis=1)
    t2 = m_out @ u
    bend_out = np.linalg.norm(m_out - np.outer(t2, u), axis=1)
    couple_in, couple_out = secondary_couples(run["phi1"], beta, t1)
    scale = float(np.max(np.abs(t1)))
    for name, ours, theirs in (("input_couple", couple_in, bend_in),
                               ("output_couple", couple_out, bend_out),
                               ("output_torque", output_torque(run["phi1"], beta, t1), t2)):
        worst = float(np.max(np.abs(ours - theirs)) / scale)
        result.checks.append(gate(
            f"{NAME}.loads.exudyn.{name}", NAME, f"{name}, max error / max |T₁| [-]", "exudyn",
            worst, 0.0, LOADS_TOL, "abs",
            f"β = {deg:g}°, r = {r:g}, T_L = {load:g} N m, one revolution at {steps} steps/period; "
            "T₁ = the moment's part along X; exudyn's input side carries 1e-6 J", error=worst))


def closed_rows(result: GroupResult) -> list[dict]:
    """Closed forms: small-angle band (order), frozen frequency, β = 0, torque extremes."""
    add = result.checks.append
    edges, errors = [], []
    for deg in SMALL_BETAS_DEG:
        beta = math.radians(deg)
        estimate = np.array(principal_band_estimate(beta))
        brackets = (estimate[0] - 0.3 * beta**2, estimate[1] + 0.3 * beta**2)
        exact = refine_edges(JointChain.single(beta), brackets, [1.0, 1.0], tol=1e-11)
        edges.append({"beta_deg": deg, "r_low": exact[0], "r_high": exact[1],
                      "estimate_low": estimate[0], "estimate_high": estimate[1]})
        errors.append(np.abs(exact - estimate))
        for side, value in zip(("r_low", "r_high"), exact):
            result.native[f"{NAME}.small_angle.beta{_tag(deg)}.{side}"] = float(value)
    errors = np.array(errors)
    ratio = SMALL_BETAS_DEG[1] / SMALL_BETAS_DEG[0]
    for i, side in enumerate(("low", "high")):
        orders = np.log(errors[1:, i] / errors[:-1, i]) / math.log(ratio)
        add(gate(f"{NAME}.closed.small_angle.order_{side}", NAME, "observed order of the "
                 "error of r = 1 ∓ β²/4 [-]", "derivation (docs/drive.md §4)", orders[-1], 4.0,
                 ORDER_TOL, "abs", f"β = {', '.join(f'{d:g}' for d in SMALL_BETAS_DEG)}°: orders "
                 f"{', '.join(f'{o:.3f}' for o in orders)} (last gated); edges to 1e-11, "
                 f"{DEFAULT_STEPS} steps/period"))
    # frozen chain: linearise ujfe's equations at rest about φ₀ (two free inertias)
    jd, jl, k = FROZEN
    beta = math.radians(20.0)
    for deg in (0.0, 45.0, 90.0):
        phi0, h = math.radians(deg), 1e-6
        drive = Drive(jl, k, JointChain.single(beta), driver_inertia=jd)
        columns = []
        for dq in (np.array([h, 0.0]), np.array([0.0, h])):
            plus = drive.accelerations(phi0 + dq[0], phi0 + dq[1], 0.0, 0.0)
            minus = drive.accelerations(phi0 - dq[0], phi0 - dq[1], 0.0, 0.0)
            columns.append((np.array(plus) - np.array(minus)) / (2.0 * h))
        omega2 = -np.linalg.eigvals(np.column_stack(columns))
        value = math.sqrt(float(np.max(omega2.real)))
        g = JointChain.single(beta).ratio(phi0)[0]
        add(gate(f"{NAME}.closed.frozen.phi{deg:g}", NAME, "two-inertia frequency [rad/s]",
                 "ω² = k (1/J1 + 1/(g² J2))", value, frozen_frequency(k, jd, jl, g), FROZEN_TOL,
                 detail=f"β = 20°, g = {float(g):.6f}; eigenvalue of ujfe's linearised equations "
                 "(central differences, h = 1e-6 rad)"))
    zero = JointChain.single(0.0)
    add(gate(f"{NAME}.closed.beta0.bands", NAME, "unstable bands in r = 0.3 … 1.6", "β = 0: none",
             len(unstable_bands(zero, 0.0, 0.3, 1.6, scan=401)), 0, 0, "abs"))
    r = np.linspace(0.3, 1.6, 131)
    add(gate(f"{NAME}.closed.beta0.modulus", NAME, "max | |μ| − 1 | [-]", "β = 0: |μ| = 1",
             float(np.max(np.abs(steady_state(zero, r, 0.0).max_modulus - 1.0))), 0.0, 1e-10,
             "abs", "131 r, ζ = 0"))
    phi = np.linspace(0.0, math.pi, 1801)
    t2 = cross_moment(phi, math.radians(20.0), 1.0)["output_torque"]
    for name, value, exact in zip(("min", "max"), (t2.min(), t2.max()),
                                  output_torque_extremes(math.radians(20.0), 1.0)):
        add(gate(f"{NAME}.closed.output_torque.{name}", NAME, f"{name} of T₂ over a revolution [N m]",
                 "T₁ cos β, T₁ / cos β", value, exact, EXACT_TOL,
                 detail="β = 20°, T₁ = 1 N m, vector algebra of the cross (1801 angles, 0 and 90° "
                 "included)"))
    return edges


R_UNIT = "r = Ω/ω_n [-]"


def chart_figure(spots: list[dict], quick: bool) -> Figure:
    """ujfe's stability chart (largest |μ|, ζ = 0) with the engines' spot points on it."""
    r = np.linspace(0.85, 1.15, 61 if quick else 151)
    beta_deg = np.linspace(0.0, 25.0, 26 if quick else 51)
    modulus = stability_chart(JointChain.single(0.0), r, np.radians(beta_deg))
    fig = Figure(figsize=(7.5, 5.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    mesh = ax.pcolormesh(r, beta_deg, np.log10(np.clip(modulus, 1.0, None)), shading="auto",
                         cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="ujfe log10 max |μ| [-] (0: stable), ζ = 0")
    for spot in spots:
        for engine, marker in (("pinocchio", "o"), ("exudyn", "x")):
            colour = "tab:red" if spot[engine] > 1.0 else "white"
            ax.plot(spot["r"], spot["beta_deg"] + (0.4 if engine == "exudyn" else -0.4), marker,
                    color=colour, markerfacecolor="none" if marker == "o" else colour, ms=8)
    ax.legend(handles=[Line2D([], [], marker="o", ls="", color="k", markerfacecolor="none",
                              label="Pinocchio |μ| (red: > 1)"),
                       Line2D([], [], marker="x", ls="", color="k", label="exudyn |μ| (red: > 1)")],
              loc="upper right")
    ax.set(xlabel="r = Ω/ω_n [-]", ylabel="bend angle β [deg]",
           title=f"Principal band: ujfe chart, engines' spot points ({ZERO_NOTE})\n"
                 "spot points at ζ = 0 (inside) and ζ = 0.02 (outside); β offset ±0.4° per engine")
    return fig


def response_figure(curves: dict) -> Figure:
    """ujfe's steady response over a revolution with both engines' samples."""
    fig = Figure(figsize=(7.5, 6.0), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 1, sharex=True)
    for ax, (name, label) in zip(axes, (("load_speed", "load speed θ̇_L [rad/s]"),
                                        ("shaft_torque", "shaft torque k x + c ẋ [N m]"))):
        angle, ours, _ = curves[("pinocchio", name)]
        ax.plot(np.degrees(angle), ours, "-", color="k", label="ujfe")
        for engine, marker in (("pinocchio", "o"), ("exudyn", "x")):
            a, _, theirs = curves[(engine, name)]
            every = max(1, len(a) // 40)
            ax.plot(np.degrees(a[::every]), theirs[::every], marker, ls="", ms=5, label=engine)
        ax.set(ylabel=label)
        ax.legend()
        ax.grid(True)
    deg, r, zeta = RESPONSE
    axes[1].set(xlabel="driver angle Ωt [deg]")
    axes[0].set_title(f"Steady response, β = {deg:g}°, r = {r:g}, ζ = {zeta:g} ({ZERO_NOTE})")
    return fig


def run(options: GroupOptions) -> GroupResult:
    result = GroupResult()
    spots, principal = floquet_rows(result, options.quick)
    curves = response_rows(result)
    loads_rows(result)
    edges = closed_rows(result)
    result.tables["drive_spot_points"] = with_units(
        pd.DataFrame(spots), r=R_UNIT, zeta="damping ratio [-]", ujfe="max |μ| [-]",
        pinocchio="max |μ| [-]", exudyn="max |μ| [-]")
    result.tables["drive_band_edges"] = pd.DataFrame(
        principal +
        [{"beta_deg": e["beta_deg"], "edge": side, "r": e[side],
          "small_angle_estimate": e[f"estimate_{side[2:]}"]} for e in edges
         for side in ("r_low", "r_high")])
    with_units(result.tables["drive_band_edges"], r=R_UNIT, small_angle_estimate=R_UNIT)
    result.figures["drive_stability_chart"] = chart_figure(spots, options.quick)
    result.figures["drive_response"] = response_figure(curves)
    result.notes.append(
        f"Classic drive J = {J:g} kg m², k = {K:g} N m/rad (ω_n = {OMEGA_N:g} rad/s); {ZERO_NOTE}. "
        f"Pinocchio at {PIN_STEPS} and exudyn at {EXU_STEPS} steps per period; tolerances from "
        "their measured step convergence (docs/drive-references.md).")
    return result


GROUP = Group(NAME, "turning drive: Floquet multipliers, response, loads vs exudyn, Pinocchio, "
              "closed forms", run, checks=tuple(CHECKS), order=45, cost=9)
