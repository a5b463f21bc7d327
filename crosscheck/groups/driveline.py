"""Check group ``driveline``: drive lines of two or more Cardan joints (issue 14).

- ``driveline.<line>.pinocchio.theta`` / ``.speed_ratio``: ujfe's chain closed form
  (``ujfe.joint.kinematics.chain_output_angle`` with ``DriveLineParameters.phases``) against
  the line rebuilt in Pinocchio from the case parameters and closed by its bearings
  (``crosscheck.engines.driveline_pinocchio``), the single joint's tolerances;
  ``.acceleration`` / ``.jerk``: the turning drive's G′ and G″ (``JointChain.ratio``) against
  the same loop differentiated twice by Pinocchio and once more by differences;
- ``driveline.<line>.exudyn.theta`` / ``.speed`` / ``.mean_speed``: the same closed form
  against the rigid line rebuilt in exudyn from the case parameters
  (``crosscheck.engines.driveline_exudyn``: 2N + 1 bodies, pins as revolute joints, bearings
  of shafts 1 … N keeping only the two rotations normal to their axes, 6 + 12N equations for
  6(2N + 1) freedoms) and time-integrated at 3000 rpm over half an input turn with the single
  joint's steps per revolution and gates (7200, quick 3600; θ_k(t) 1e-6 rad, θ_k'(t) 1e-5,
  mean speed 1e-6), for all 7 lines; each row is the largest error over every shaft 1 … N
  (the intermediate shafts against the chain of the joints before them, so that a wrong
  intermediate bearing shows even where the output does not feel it); the details name the
  worst shaft, the output shaft's own error, the equation count and exudyn's DOF /
  redundant-constraint count; error rows name the reason when exudyn cannot run;
- ``driveline.<line>.constant_velocity``: the spread of θ_N'/φ' of the lines that should turn
  at constant velocity (equal angles, yokes compensating the bend planes), against 0;
- ``driveline.<case>.mechanism_count.ujfe`` / ``.exudyn`` (each against the mobility of
  the topology) / ``.exudyn.modeNN`` / ``.exudyn.modeNN.mac``: the flexible line rebuilt in
  exudyn from ujfe's mesh, Richardson-extrapolated from the 1x/2x/4x meshes, with the modal
  group's gates (``crosscheck.compare.flexible.mode_rows``);
- ``driveline.turning.*``: the turning drive (``ujfe.drive``) of an in-phase Z line has no
  unstable band and its Floquet multipliers stay on the unit circle; a 90° out-of-phase line
  has a wider principal band than one joint.
"""
from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from crosscheck.compare.flexible import (
    exudyn_available,
    mechanism_row,
    mode_rows,
    reason,
    solved_levels,
    track_modes,
)
from crosscheck.core.group import GroupOptions, GroupResult, with_units
from crosscheck.core.records import error_row, gate
from crosscheck.core.registry import Group
from ujfe.drive.chain import JointChain
from ujfe.drive.floquet import steady_state, unstable_bands
from ujfe.joint import kinematics as kin
from ujfe.joint.cases import CASES_DIR, read_case
from ujfe.joint.driveline import DriveJoint, DriveLineParameters, DriveShaft

NAME = "driveline"
EXAMPLES = CASES_DIR / "drivelines"
PIN_THETA_TOL = 1e-10      # rad, abs (the single joint's, crosscheck/groups/kinematics.py)
PIN_RATIO_TOL = 1e-9       # rel
CV_TOL = 1e-12             # spread of the speed ratio of a constant-velocity line
UNIT_CIRCLE_TOL = 1e-9     # | |mu| - 1 | of the in-phase Z line's multipliers
FLEX_LEVELS, GATED = (1, 2, 4), 10   # modes 11-12 (101 Hz) need 8x for exudyn
PIN_ACC_TOL = 1e-12        # abs, round-off of the closed loop (≤ 1.1e-16 measured)
PIN_JERK_TOL = 1e-10       # abs, Richardson differences, h⁴ and ε/h (≤ 1.7e-13 measured)
SAMPLES, QUICK_SAMPLES = 720, 120  # G′ and G″ on the quick grid only: 5 loop closures a point
PINOCCHIO_ROWS = (("theta", "output angle [rad]"), ("speed_ratio", "ratio"),
                  ("acceleration", "d²θ_N/dφ² [1/rad]"), ("jerk", "d³θ_N/dφ³ [1/rad²]"))
# exudyn rigid time integration (crosscheck.engines.driveline_exudyn): the single joint's
# gates and sampling (crosscheck/groups/kinematics.py, FULL and QUICK) at 3000 rpm, over half
# an input turn (the speed ratio's period, so both its extremes and one whole period of the
# mean); the lines with fluctuating and constant output speed, in and out of one plane.
EXU_THETA_TOL = 1e-6       # rad, abs
EXU_SPEED_TOL = 1e-5       # rel
EXU_MEAN_SPEED_TOL = 1e-6  # rel
EXU_SPEED = 3000.0 * 2.0 * math.pi / 60.0   # rad/s
EXU_STEPS, QUICK_EXU_STEPS = 7200, 3600      # per input revolution
EXU_REVOLUTIONS = 0.5
EXU_LINES = ("z", "w", "unequal", "out_of_phase", "3d", "3d_uncompensated", "three_joints")
EXU_ROWS = {"theta": ("shaft angles theta_k(t) - theta_k(0), k = 1..N [rad]", EXU_THETA_TOL, "abs"),
            "speed": ("shaft speeds theta_k'(t), k = 1..N [rad/s]", EXU_SPEED_TOL, "rel"),
            "mean_speed": ("mean output speed [rad/s]", EXU_MEAN_SPEED_TOL, "rel")}


def _line(*joints) -> DriveLineParameters:
    return DriveLineParameters(joints=tuple(DriveJoint(*j) for j in joints),
                               shafts=(DriveShaft(),) * (len(joints) + 1))


def arrangements() -> dict[str, tuple[DriveLineParameters, bool]]:
    """name -> (line, whether it should turn at constant velocity)."""
    return {
        "z": (read_case("propshaft-z"), True),
        "w": (read_case("propshaft-w"), True),
        "unequal": (read_case(EXAMPLES / "propshaft-unequal.toml"), False),
        "out_of_phase": (read_case(EXAMPLES / "propshaft-out-of-phase.toml"), False),
        "3d": (read_case(EXAMPLES / "propshaft-3d.toml"), True),
        "3d_uncompensated": (_line((10.0, 0.0, 0.0), (10.0, 60.0, 0.0)), False),
        "three_joints": (_line((8.0, 0.0, 0.0), (12.0, 180.0, 30.0), (6.0, 45.0, -20.0)), False),
    }


def _pinocchio_line(p: DriveLineParameters):
    from crosscheck.engines import driveline_pinocchio as dp

    rad = [[math.radians(getattr(j, f)) for j in p.joints] for f in ("bend_deg", "plane_deg", "phase_deg")]
    spacings = [a.yoke_offset + s.length + b.yoke_offset
                for a, s, b in zip(p.joints[:-1], p.shafts[1:-1], p.joints[1:])]
    return dp.DriveLine(dp.reference_line(*rad, spacings))


def kinematics_rows(options: GroupOptions, out: GroupResult) -> dict:
    phi = np.linspace(0.0, 2.0 * math.pi, (QUICK_SAMPLES if options.quick else SAMPLES) + 1)[:-1]
    curves, table = {}, []
    for name, (p, constant) in arrangements().items():
        theta = kin.chain_output_angle(phi, p.bends, p.phases)
        theta = theta - theta[0]
        ratio = kin.chain_speed_ratio(phi, p.bends, p.phases)
        curves[name] = (theta - phi, ratio)
        if not options.quick:   # extremes sampled on the grid: the quick grid is coarser
            out.native[f"{NAME}.{name}.ratio_max"] = float(ratio.max())
            out.native[f"{NAME}.{name}.ratio_min"] = float(ratio.min())
        prefix = f"{NAME}.{name}"
        if constant:
            spread = float(ratio.max() - ratio.min())
            out.checks.append(gate(f"{prefix}.constant_velocity", NAME,
                                   "spread of theta_N'/phi' over a turn [-]", "closed form",
                                   spread, 0.0, CV_TOL, "abs", error=spread))
        derivative_phi = phi[::len(phi) // QUICK_SAMPLES]
        try:
            line = _pinocchio_line(p)
            s = line.sample(phi, derivatives=len(derivative_phi) == len(phi))
            d = s if len(derivative_phi) == len(phi) else line.sample(derivative_phi, True)
        except Exception as failure:  # an engine failure is a row, never a crash
            out.checks += [error_row(f"{prefix}.pinocchio.{k}", NAME, q, "pinocchio", reason(failure))
                           for k, q in PINOCCHIO_ROWS]
            continue
        d_theta = float(np.max(np.abs(theta - s["theta"])))
        d_ratio = float(np.max(np.abs(ratio / s["ratio"] - 1.0)))
        detail = f"{len(phi)} points, loop residual <= {s['residual']:.1e}"
        out.checks += [
            gate(f"{prefix}.pinocchio.theta", NAME, "output angle theta_N(phi) - theta_N(0) [rad]",
                 "pinocchio", d_theta, 0.0, PIN_THETA_TOL, "abs", detail, error=d_theta),
            gate(f"{prefix}.pinocchio.speed_ratio", NAME, "speed ratio theta_N'/phi' [-]",
                 "pinocchio", d_ratio, 0.0, PIN_RATIO_TOL, "abs", detail, error=d_ratio)]
        _, G1, G2 = JointChain.of_driveline(p).ratio(derivative_phi)
        detail = (f"{len(derivative_phi)} points; ujfe.drive.chain.JointChain.ratio (the turning "
                  f"drive's G′, G″) against Pinocchio's loop at the acceleration level, its "
                  f"third derivative by Richardson central differences (h = {d['jerk_step']:g} rad)")
        for key, ujfe_value, engine, tolerance, quantity in (
                ("acceleration", G1, d["acceleration"], PIN_ACC_TOL, PINOCCHIO_ROWS[2][1]),
                ("jerk", G2, d["jerk"], PIN_JERK_TOL, PINOCCHIO_ROWS[3][1])):
            worst = float(np.max(np.abs(ujfe_value - engine)))
            out.checks.append(gate(f"{prefix}.pinocchio.{key}", NAME, quantity, "pinocchio",
                                   worst, 0.0, tolerance, "abs", detail, error=worst))
        b = [j.bend_deg for j in p.joints]
        table.append({"line": name, "bends_deg": b, "planes_deg": [j.plane_deg for j in p.joints],
                      "phases_deg": [j.phase_deg for j in p.joints],
                      "ratio_max": ratio.max(), "ratio_min": ratio.min(),
                      "pinocchio_max_abs_theta_error_rad": d_theta,
                      "pinocchio_max_rel_ratio_error": d_ratio})
    b1, b2 = math.radians(10.0), math.radians(5.0)
    exact, approx = kin.equivalent_bend_angle(b1, b2), kin.approximate_equivalent_bend_angle(b1, b2)
    out.notes.append(f"Unequal angles 10° and 5°, yokes in phase: the line is one joint at "
                     f"β_e = acos(cos β₁/cos β₂) = {math.degrees(exact):.5f}°; the small-angle "
                     f"√(β₁² − β₂²) = {math.degrees(approx):.5f}° is "
                     f"{100 * (approx / exact - 1):+.3f} % off.")
    out.tables["driveline_kinematics"] = pd.DataFrame(table)
    out.figures["driveline_speed_ratio"] = _figure(np.degrees(phi), curves)
    return curves


def _exudyn_line(p: DriveLineParameters):
    """The rigid line's joints and shafts for ``crosscheck.engines.driveline_exudyn``."""
    from crosscheck.engines import driveline_exudyn as de

    joints = [de.Joint(math.radians(j.bend_deg), math.radians(j.plane_deg),
                       math.radians(j.phase_deg), j.yoke_offset, j.cross_pin_length,
                       j.cross_pin_diameter) for j in p.joints]
    return joints, [de.Shaft(s.length, s.diameter) for s in p.shafts]


def exudyn_line_checks(name: str, p: DriveLineParameters, steps_per_revolution: int,
                       revolutions: float = EXU_REVOLUTIONS) -> tuple[list, dict]:
    """The three exudyn rows of one line and its table row; error rows naming the reason
    when exudyn cannot run or fails."""
    prefix = f"{NAME}.{name}.exudyn"
    missing = exudyn_available()
    try:
        if missing:
            raise RuntimeError(missing)
        from crosscheck.engines import driveline_exudyn as de

        start = time.perf_counter()
        run = de.simulate(*_exudyn_line(p), EXU_SPEED, revolutions, steps_per_revolution)
        seconds = time.perf_counter() - start
    except Exception as failure:  # an engine failure is a row, never a crash
        why = missing or reason(failure)
        return [error_row(f"{prefix}.{k}", NAME, q, "exudyn", why, tol, kind)
                for k, (q, tol, kind) in EXU_ROWS.items()], {"line": name, "error": why}
    w = EXU_SPEED
    phi = w * run.time      # gated at the prescribed phi = phi' t, so drive drift would count
    bends, phases = p.bends, p.phases
    closed, ratio = [], []
    for k in range(1, len(bends) + 1):    # shafts 1 ... N: the chain of the first k joints
        theta = kin.chain_output_angle(phi, bends[:k], phases[:k])
        closed.append(theta - theta[0])
        ratio.append(kin.chain_speed_ratio(phi, bends[:k], phases[:k]))
    closed, speed = np.array(closed), w * np.array(ratio)
    d_theta = np.abs(run.theta - closed)
    d_speed = np.abs(run.theta_dot / speed - 1.0)
    means = np.trapezoid(run.theta_dot, run.time, axis=1) / (run.time[-1] - run.time[0])
    d_mean = np.abs(means / w - 1.0)
    drift = float(np.max(np.abs(run.phi - phi)))
    note = (f"{len(run.time) - 1} generalized-alpha steps of {run.step:.3g} s "
            f"({math.degrees(phi[-1]):.0f} deg at 3000 rpm, {seconds:.1f} s), "
            f"{run.equations} equations for {run.freedoms} freedoms, {run.freedom} DOF, "
            f"{run.redundant} redundant, max |phi - phi' t| = {drift:.1e} rad")

    def worst(key, errors, value, expected):
        """The row of the largest error over every shaft 1 ... N and sample; the detail
        names the shaft, where, and the output shaft's own largest error."""
        k, i = np.unravel_index(int(np.argmax(errors)), errors.shape)
        quantity, tol, kind = EXU_ROWS[key]
        return gate(f"{prefix}.{key}", NAME, quantity, "exudyn", value[k, i], expected[k, i], tol,
                    kind, f"max over shafts 1..{len(bends)}, worst shaft {k + 1} at "
                    f"phi={math.degrees(phi[i]):.2f} deg; output shaft {errors[-1].max():.1e}; {note}",
                    error=errors[k, i])

    q, tol, kind = EXU_ROWS["mean_speed"]
    k = int(np.argmax(d_mean))
    checks = [worst("theta", d_theta, run.theta, closed),
              worst("speed", d_speed, run.theta_dot, speed),
              gate(f"{prefix}.mean_speed", NAME, q, "exudyn", means[k], w, tol, kind,
                   f"trapezoid mean of theta_k' over {math.degrees(phi[-1]):.0f} deg vs phi', "
                   f"worst shaft {k + 1} of 1..{len(bends)}; output shaft {d_mean[-1]:.1e}",
                   error=d_mean[k])]
    row = {"line": name, "joints": len(bends), "steps": len(run.time) - 1,
           "max_abs_theta_error_rad": float(d_theta.max()),
           "max_rel_speed_error": float(d_speed.max()),
           "max_rel_mean_speed_error": float(d_mean.max()),
           "output_max_abs_theta_error_rad": float(d_theta[-1].max()),
           "output_max_rel_speed_error": float(d_speed[-1].max()),
           "equations": run.equations, "freedoms": run.freedoms, "dof": run.freedom,
           "redundant": run.redundant, "seconds": seconds}
    return checks, row


def exudyn_rows(options: GroupOptions, out: GroupResult) -> None:
    lines = arrangements()
    steps = QUICK_EXU_STEPS if options.quick else EXU_STEPS
    table = []
    for name in EXU_LINES:
        checks, row = exudyn_line_checks(name, lines[name][0], steps)
        out.checks += checks
        table.append(row)
    out.tables["driveline_exudyn"] = pd.DataFrame(table)


def _figure(phi_deg, curves) -> Figure:
    fig = Figure(figsize=(9, 7.0), layout="constrained")
    FigureCanvasAgg(fig)
    top, bottom = fig.subplots(2, 1, sharex=True)
    for name, (lag, ratio) in curves.items():
        top.plot(phi_deg, np.degrees(lag), label=name)
        bottom.plot(phi_deg, ratio, label=name)
    top.set_ylabel("θ_N − θ_N(0) − φ [deg]")
    bottom.set_ylabel("θ_N'/φ' [-]")
    bottom.set_xlabel("input angle φ [deg]")
    # one legend for both panels (same line, same colour): drive-line names
    fig.legend(*top.get_legend_handles_labels(), loc="outside lower center", fontsize=7, ncol=4,
               title="drive line")
    top.set_title("Drive lines, closed form (Pinocchio agrees to 1e-15): output lag over a turn")
    bottom.set_title("output/input speed ratio (1: constant velocity)", fontsize=9)
    return fig


def flexible_rows(options: GroupOptions, out: GroupResult) -> None:
    missing = exudyn_available()
    cases = ("propshaft-z", str(EXAMPLES / "propshaft-3d.toml"))
    for case in cases:
        label = case.rsplit("/", 1)[-1].removesuffix(".toml")
        if missing:
            out.checks.append(error_row(f"{NAME}.{label}.mechanism_count", NAME,
                                        "zero-frequency modes", "exudyn", missing))
            continue
        # the full ladder in quick runs too: Richardson needs three levels
        levels = list(solved_levels(case, FLEX_LEVELS, GATED + 6))
        # each engine's zero modes against the mobility of the topology, not each other
        out.checks += [mechanism_row(NAME, label, levels, engine) for engine in ("ujfe", "exudyn")]
        # frequency and MAC gates as the modal group and the campaign write them
        rows, table, _ = mode_rows(NAME, label, track_modes(levels, GATED), levels)
        out.checks += rows
        for k in range(GATED):
            out.native[f"{NAME}.{label}.mode{k + 1:02d}_hz"] = float(levels[0].ujfe_f[k])
        table.insert(0, "case", label)
        table.insert(2, "ujfe_1x_hz", levels[0].ujfe_f[:GATED])
        out.tables[f"driveline_frequencies_{label.replace('-', '_')}"] = table


def turning_rows(options: GroupOptions, out: GroupResult) -> None:
    beta = math.radians(20.0)
    z = JointChain.of_driveline(_line((20.0, 0.0, 0.0), (20.0, 180.0, 0.0)))
    r = np.linspace(0.3, 1.6, 27)
    moduli = np.abs(steady_state(z, r).multipliers)
    off = float(np.nanmax(np.abs(moduli - 1.0)))
    out.checks.append(gate(f"{NAME}.turning.z_in_phase.unit_circle", NAME,
                           "max | |mu| - 1 | over r = 0.3 … 1.6, beta 2 x 20 deg, undamped",
                           "closed form", off, 0.0, UNIT_CIRCLE_TOL, "abs", error=off))
    scan = 201 if options.quick else 801
    bands = {"z_in_phase": unstable_bands(z, scan=scan),
             "single": unstable_bands(JointChain.single(beta), scan=scan),
             "z_out_of_phase": unstable_bands(JointChain.of_driveline(
                 _line((20.0, 0.0, 0.0), (20.0, 180.0, 90.0))), scan=scan)}
    out.checks.append(gate(f"{NAME}.turning.z_in_phase.bands", NAME, "unstable bands in r = 0.3 … 1.6",
                           "closed form", len(bands["z_in_phase"]), 0, 0.0, "abs"))
    width = {k: max((b.r_high - b.r_low for b in v), default=0.0) for k, v in bands.items()}
    ratio = width["z_out_of_phase"] / width["single"]
    out.checks.append(gate(f"{NAME}.turning.out_of_phase_wider", NAME,
                           "widest band, 90 deg out of phase / one joint (> 1)", "closed form",
                           ratio, 1.0, 0.0, "abs", f"widths {width}",
                           error=0.0 if ratio > 1.0 else 1.0))
    if not options.quick:       # band edges from the coarser quick scan are not the baseline's
        for k, w in width.items():
            out.native[f"{NAME}.turning.{k}.widest_band"] = w
    out.tables["driveline_turning_bands"] = with_units(pd.DataFrame(
        [{"line": k, **b.to_dict()} for k, v in bands.items() for b in v]),
        r_low="r = Ω/ω_n [-]", r_high="r = Ω/ω_n [-]")


def run(options: GroupOptions) -> GroupResult:
    out = GroupResult()
    seconds = {}
    for part, rows in (("kinematics", kinematics_rows), ("exudyn kinematics", exudyn_rows),
                       ("flexible", flexible_rows), ("turning", turning_rows)):
        start = time.perf_counter()
        rows(options, out)
        seconds[part] = time.perf_counter() - start
    out.notes.append("Wall time: " + ", ".join(f"{k} {v:.1f} s" for k, v in seconds.items()) + ".")
    return out


GROUP = Group(
    NAME, "drive lines of two or more joints: chain kinematics vs Pinocchio, flexible line vs "
    "exudyn, turning-drive stability", run,
    checks=(("driveline.LINE.pinocchio.theta / speed_ratio",
             "chain closed form vs Pinocchio loop closure, 1e-10 rad / 1e-9"),
            ("driveline.LINE.pinocchio.acceleration / jerk",
             "the drive's G′, G″ vs Pinocchio's loop acceleration and its derivative, 1e-12 / 1e-10"),
            ("driveline.LINE.constant_velocity", "spread of the speed ratio of CV lines, 1e-12"),
            ("driveline.LINE.exudyn.theta / speed / mean_speed",
             "chain closed form vs exudyn rigid time integration at 3000 rpm (7 lines, half a "
             "turn), every shaft 1..N: theta_k(t) 1e-6 rad, theta_k'(t) 1e-5, mean speed 1e-6"),
            ("driveline.CASE.mechanism_count.ujfe / .exudyn / exudyn.modeNN[.mac]",
             "flexible line vs exudyn: zero modes, 10 frequencies 1e-3, MAC 0.99"),
            ("driveline.turning.*", "in-phase Z: no band, |mu| = 1; out of phase: wider band")),
    order=60, cost=18)
