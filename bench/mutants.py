"""The harness's sensitivity, measured (issue 11 item 6): planted physics and harness mutants.

Each mutant is one exact text substitution (file, old, new; ``old`` must occur exactly once,
so a refactor that breaks a mutant fails here loudly). It is applied to a fresh copy of the
tracked files (``git ls-files``, no .git) and that copy then runs

1. the test suite, ``python -m pytest -q -x -p no:cacheprovider --junitxml=…``, the test files
   in a fixed order: for a physics mutant the purposeful physics files first
   (``PHYSICS_TESTS``: closed forms, invariants, ujfe against the engines), so the first
   failure is in a physics file exactly when some physics test catches it; for a harness
   mutant the harness's own test files first (``HARNESS_TESTS``). The first failing test id
   is recorded;
2. the check groups one at a time, ``python -m crosscheck GROUP --workers 1`` (the sampling
   ``crosscheck all`` and CI use; ``--quick`` passes ``--quick`` on, a coarser sampling that
   leaves out most of the term cases and damped configurations), in ``GROUPS`` order, stopping
   at the first group with a caught row. A row *catches* the mutant when it is an independent
   gate (any group but ``baseline``) that passes on the unmutated tree's run (``reference``)
   and fails or errors on the mutated one. ``study`` has no gates and is not run.

*Changes a built-in result*: the native (ujfe-only) quantities of the groups run — the
baseline comparison's ``regressions.csv`` (every quantity that moved from, or is not in,
``reports/baseline/native.json``, with its value) — differ from the unmutated run's, or
an independent gate caught it (a gate that passed then failed compares a result that moved).
A mutant stopped early at group G is compared on the groups up to G only.

    OPENBLAS_NUM_THREADS=1 python bench/mutants.py [--jobs 2] [--quick] [--only NAME …] [--list]

writes ``bench/mutants.csv`` and ``bench/mutants.md`` (rewritten after every mutant).
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import xml.etree.ElementTree as ET
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
PYTHON = sys.executable
GROUPS = ("analytical", "kinematics", "modal", "drive", "driveline", "frf", "campaign")
PHYSICS_TESTS = (
    "test_physics", "test_element", "test_builder", "test_mobility", "test_energy", "test_model",
    "test_inclined", "test_kinematics", "test_dynamics", "test_grid", "test_driveline",
    "test_exudyn_dynamics", "test_driveline_exudyn", "test_sections_engine", "test_drive",
    "test_drive_engines", "test_exudyn_modal", "test_placement")
HARNESS_TESTS = ("test_gate_tolerances", "test_crosscheck", "test_drive_group", "test_architecture")
OTHER_TESTS = ("test_properties", "test_vtk", "test_cli", "test_cli_dynamics", "test_plots",
               "test_bad_input")
PYTEST_TIMEOUT = 900
GROUP_TIMEOUT = 600


@dataclass(frozen=True)
class Mutant:
    """One substitution: ``old`` (occurring once in ``file``) becomes ``new``."""
    name: str
    module: str
    kind: str           # "physics" or "harness"
    file: str
    old: str
    new: str
    why: str = ""


M = Mutant
MUTANTS = [
    # --- sections ---------------------------------------------------------------------------
    M("rect-kappa", "fe/sections", "physics", "ujfe/fe/sections.py",
      "(12.0 + 11.0 * poisson)", "(12.0 + 1.0 * poisson)", "Cowper's rectangle κ misprinted"),
    M("circle-J-half", "fe/sections", "physics", "ujfe/fe/sections.py",
      "Section(shape, A, I, I, 2.0 * I, kappa, kappa)", "Section(shape, A, I, I, 1.0 * I, kappa, kappa)",
      "circle torsion constant I instead of the polar 2I"),
    M("rect-torsion-series", "fe/sections", "physics", "ujfe/fe/sections.py",
      "192.0 / math.pi**5", "192.0 / math.pi**4", "Saint-Venant series coefficient"),
    M("shear-modulus-sign", "fe/sections", "physics", "ujfe/fe/sections.py",
      "self.E / (2.0 * (1.0 + self.poisson))", "self.E / (2.0 * (1.0 - self.poisson))", "G = E/2(1−ν)"),
    M("rect-Iy-Iz-swap", "fe/sections", "physics", "ujfe/fe/sections.py",
      "Iy=width * height**3 / 12.0, Iz=height * width**3 / 12.0",
      "Iy=height * width**3 / 12.0, Iz=width * height**3 / 12.0",
      "width and height swapped (the built-in yokes are square)"),
    # --- element ----------------------------------------------------------------------------
    M("shear-phi-half", "fe/element", "physics", "ujfe/fe/element.py",
      "phi_y = 12.0 * E * Iz", "phi_y = 6.0 * E * Iz", "φ = 6EI/κGAL² in one plane"),
    M("bending-k-sign", "fe/element", "physics", "ujfe/fe/element.py",
      "(2 - phi) * L2", "(2 + phi) * L2", "Timoshenko stiffness term (2 − φ)L² signed wrong"),
    M("bending-m-term", "fe/element", "physics", "ujfe/fe/element.py",
      "13 / 35 + 7 * p / 10 + p2 / 3", "13 / 35 + 7 * p / 10 + p2 / 4", "consistent-mass φ² term"),
    M("torsion-mass", "fe/element", "physics", "ujfe/fe/element.py",
      "rho * (Iy + Iz) * L, consistent_pair", "rho * Iy * L, consistent_pair",
      "polar mass moment from one second moment"),
    M("axial-lumped", "fe/element", "physics", "ujfe/fe/element.py",
      "np.array([[2.0, 1.0], [1.0, 2.0]]) / 6.0", "np.array([[2.0, 0.0], [0.0, 2.0]]) / 6.0",
      "axial/torsional mass coupling dropped"),
    M("rotary-term-sign", "fe/element", "physics", "ujfe/fe/element.py",
      "(1 / 10 - p / 2) * L", "(1 / 10 + p / 2) * L", "rotary-inertia coupling term"),
    M("to-global-transposed", "fe/element", "physics", "ujfe/fe/element.py",
      "np.swapaxes(big, 1, 2) @ matrices @ big", "big @ matrices @ np.swapaxes(big, 1, 2)",
      "Λ k Λᵀ instead of Λᵀ k Λ"),
    M("frame-left-handed", "fe/element", "physics", "ujfe/fe/element.py",
      "ez = cross(ex, ey)", "ez = cross(ey, ex)", "left-handed element frame"),
    # --- builder / geometry ------------------------------------------------------------------
    M("pin1-psi-sign", "joint/builder", "physics", "ujfe/joint/builder.py",
      "pin1 = np.array([0.0, -math.sin(psi), math.cos(psi)])",
      "pin1 = np.array([0.0, math.sin(psi), math.cos(psi)])", "ψ measured the other way"),
    M("yoke-offset-out", "joint/builder", "physics", "ujfe/joint/builder.py",
      "exit_node = b.node(c + j.yoke_offset * j.output_axis",
      "exit_node = b.node(c + 0.9 * j.yoke_offset * j.output_axis", "output yoke root misplaced"),
    M("half-pin-length", "joint/builder", "physics", "ujfe/joint/builder.py",
      "c, half_pin = j.centre, 0.5 * j.cross_pin_length",
      "c, half_pin = j.centre, 0.45 * j.cross_pin_length", "cross pin 10 % short"),
    M("output-shaft-diameter", "joint/builder", "physics", "ujfe/joint/builder.py",
      "hollow_circle(p.output_shaft_diameter, p.output_shaft_bore",
      "hollow_circle(p.input_shaft_diameter, p.output_shaft_bore",
      "output shaft takes the input's diameter (equal in every built-in case)"),
    # --- assembly / constraints --------------------------------------------------------------
    M("support-springs-dropped", "fe/assembly", "physics", "ujfe/fe/assembly.py",
      "return (assemble(k_el, dofs, n_dofs, support_springs(mesh), indices),",
      "return (assemble(k_el, dofs, n_dofs, None, indices),", "elastic supports' springs lost"),
    M("pin-axis-rolled", "fe/constraints", "physics", "ujfe/fe/constraints.py",
      "axes = np.array([j.axis for j in pin_joints], dtype=float).reshape(-1, 3)",
      "axes = np.roll(np.array([j.axis for j in pin_joints], dtype=float).reshape(-1, 3), 1, axis=1)",
      "the free rotation about the wrong axis"),
    M("clamp-five-dofs", "fe/constraints", "physics", "ujfe/fe/constraints.py",
      '"clamped": np.arange(6)', '"clamped": np.arange(5)', "a clamp leaves rz free"),
    # --- mechanisms --------------------------------------------------------------------------
    M("mechanism-pin-locked", "fe/mechanisms", "physics", "ujfe/fe/mechanisms.py",
      "rows += [diff[:3], (np.eye(3) - np.outer(axis, axis)) @ diff[3:]]",
      "rows += [diff[:3], diff[3:]]", "zero-mode count with the pins' rotation locked"),
    M("mechanism-elastic-held", "fe/mechanisms", "physics", "ujfe/fe/mechanisms.py",
      "held = np.flatnonzero(support.stiffness > 0.0)", "held = np.flatnonzero(support.stiffness < 0.0)",
      "elastic supports hold nothing in the zero-mode count"),
    # --- modal -------------------------------------------------------------------------------
    M("hz-conversion", "analysis/modal", "physics", "ujfe/analysis/modal.py",
      "np.sqrt(np.clip(omega2, 0.0, None)) / (2.0 * np.pi))",
      "np.sqrt(np.clip(omega2, 0.0, None)) / np.pi)", "ω/π for ω/2π"),
    M("mass-normalisation", "analysis/modal", "physics", "ujfe/analysis/modal.py",
      "vectors /= np.sqrt(nu)", "vectors /= nu", "shapes not M-normalised"),
    M("omega-property", "analysis/modal", "physics", "ujfe/analysis/modal.py",
      "return 2.0 * np.pi * self.frequencies_hz", "return np.pi * self.frequencies_hz",
      "ModalResult.omega off by 2"),
    # --- damping / state space / FRF / condensation -------------------------------------------
    M("rayleigh-b", "analysis/damping", "physics", "ujfe/analysis/damping.py",
      "2 * zeta * w1 * w2 / (w1 + w2), 2 * zeta / (w1 + w2)",
      "2 * zeta * w1 * w2 / (w1 + w2), zeta / (w1 + w2)", "Rayleigh b halved"),
    M("modal-damping-factor", "analysis/damping", "physics", "ujfe/analysis/damping.py",
      "(2.0 * checked_zeta(zeta, len(omega)) * omega)", "(checked_zeta(zeta, len(omega)) * omega)",
      "modal damping ζω for 2ζω"),
    M("statespace-C", "analysis/statespace", "physics", "ujfe/analysis/statespace.py",
      "A2 = np.block([[Z, Mw], [Mw, Cw / s]])", "A2 = np.block([[Z, Mw], [Mw, 2 * Cw / s]])",
      "damping doubled in the 2N pencil"),
    M("frf-modal-damping", "analysis/frf", "physics", "ujfe/analysis/frf.py",
      "den = omega**2 - W**2 + 2j * checked_zeta", "den = omega**2 - W**2 + 1j * checked_zeta",
      "modal FRF with ζ halved"),
    M("frf-direct-sign", "analysis/frf", "physics", "ujfe/analysis/frf.py",
      "H[k] = np.linalg.solve(Ks - w * w * Ms + 1j * w * Cs, F)[r]",
      "H[k] = np.linalg.solve(Ks - w * w * Ms - 1j * w * Cs, F)[r]", "direct FRF damping sign"),
    M("schur-sign", "analysis/condensation", "physics", "ujfe/analysis/condensation.py",
      "D[k] = Zbb - Zbi @ X", "D[k] = Zbb + Zbi @ X", "dynamic stiffness Schur complement sign"),
    M("cb-constraint-modes", "analysis/condensation", "physics", "ujfe/analysis/condensation.py",
      "T[np.ix_(i, np.arange(len(b)))] = Psi", "T[np.ix_(i, np.arange(len(b)))] = -Psi",
      "Craig–Bampton static modes signed wrong"),
    # --- substructure ------------------------------------------------------------------------
    M("substructure-rayleigh", "analysis/substructure", "physics", "ujfe/analysis/substructure.py",
      "rayleigh_damping(M, K, *rayleigh)[sub]", "rayleigh_damping(M, K, rayleigh[0], 0.0)[sub]",
      "substructures lose stiffness-proportional damping"),
    # --- kinematics --------------------------------------------------------------------------
    M("theta-closed-form", "joint/kinematics", "physics", "ujfe/joint/kinematics.py",
      "c * c_psi**2 + s_psi**2)", "c_psi**2 + c * s_psi**2)", "θ(ψ) with cos α misplaced"),
    M("speed-ratio-phase", "joint/kinematics", "physics", "ujfe/joint/kinematics.py",
      "np.cos(alpha) / (1.0 - np.sin(alpha) ** 2 * np.cos(psi) ** 2)",
      "np.cos(alpha) / (1.0 - np.sin(alpha) ** 2 * np.sin(psi) ** 2)", "θ'/ψ' 90° out of phase"),
    M("acceleration-2psi", "joint/kinematics", "physics", "ujfe/joint/kinematics.py",
      "s2 * np.sin(2.0 * psi) / (1.0", "s2 * np.sin(psi) / (1.0", "θ'' with sin ψ for sin 2ψ"),
    # --- drive -------------------------------------------------------------------------------
    M("chain-ratio-phase", "drive/chain", "physics", "ujfe/drive/chain.py",
      "d = 1.0 - 0.5 * s2 * (1.0 + c2psi)", "d = 1.0 - 0.5 * s2 * (1.0 - c2psi)",
      "g(ψ) 90° out of phase"),
    M("chain-G2-composition", "drive/chain", "physics", "ujfe/drive/chain.py",
      "g2 * G**3 + 3.0 * g1 * G * G1 + g * G2", "g2 * G**3 + 2.0 * g1 * G * G1 + g * G2",
      "second derivative of a chain's composition"),
    M("drive-centripetal", "drive/model", "physics", "ujfe/drive/model.py",
      "-(self.load_inertia * G * G1 * rate_phi**2", "-(self.load_inertia * G1 * rate_phi**2",
      "J_L G G′ φ̇² loses a G"),
    M("drive-zeta", "drive/model", "physics", "ujfe/drive/model.py",
      "self.damping / (2.0 * math.sqrt(", "self.damping / (math.sqrt(", "ζ = c/√(kJ)"),
    M("frozen-frequency-g", "drive/model", "physics", "ujfe/drive/model.py",
      "1.0 / (np.asarray(g) ** 2 * load_inertia)", "1.0 / (np.asarray(g) * load_inertia)",
      "load inertia seen at the shaft g J_L for g² J_L"),
    M("floquet-product-rule", "drive/floquet", "physics", "ujfe/drive/floquet.py",
      "(G1 * G1 + G * G2)", "(G * G2)", "variational coefficient loses the G′² of the product rule"),
    M("driveline-plane-sign", "joint/driveline", "physics", "ujfe/joint/driveline.py",
      "phases[-1] + delta - gamma - 0.5 * math.pi", "phases[-1] + delta + gamma - 0.5 * math.pi",
      "a joint's bend-plane angle read the other way in the chain phases"),
    # --- harness-weakening -------------------------------------------------------------------
    M("H-modal-tolerance", "crosscheck/compare/flexible", "harness", "crosscheck/compare/flexible.py",
      "FREQUENCY_TOLERANCE = 1.0e-3", "FREQUENCY_TOLERANCE = 1.0e-1", "loosened tolerance"),
    M("H-modal-self", "crosscheck/compare/flexible", "harness", "crosscheck/compare/flexible.py",
      "f_u, f_x = extrapolate(tracked.ujfe[k]), extrapolate(tracked.exudyn[k])",
      "f_u, f_x = extrapolate(tracked.ujfe[k]), extrapolate(tracked.ujfe[k])",
      "the frequency gate compares ujfe with itself"),
    M("H-analytical-skipped", "crosscheck/groups/analytical", "harness", "crosscheck/groups/analytical.py",
      "    beam_rows(result)\n    joint_rows(result)\n", "    beam_rows(result)\n",
      "the joint's checks silently skipped"),
    M("H-pinocchio-replaced", "crosscheck/groups/kinematics", "harness", "crosscheck/groups/kinematics.py",
      'EngineSamples("pinocchio", sweep.psi, sweep.theta,',
      'EngineSamples("pinocchio", sweep.psi, kin.output_angle(sweep.psi, math.radians(alpha_deg)),',
      "Pinocchio's θ replaced by ujfe's closed form"),
    M("H-gate-10x", "crosscheck/core/records", "harness", "crosscheck/core/records.py",
      "ok = math.isfinite(err) and err <= tolerance", "ok = math.isfinite(err) and err <= 10 * tolerance",
      "every gate 10x looser"),
    M("H-frf-peak-tolerance", "crosscheck/groups/frf", "harness", "crosscheck/groups/frf.py",
      "PEAK_TOLERANCE = 1e-3", "PEAK_TOLERANCE = 1e-1", "loosened tolerance"),
]


def tracked_copy(dest: Path) -> None:
    """The tracked files of ROOT as they are in its work tree, without .git."""
    files = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-z"], check=True,
                           capture_output=True).stdout.decode().split("\0")
    for name in filter(None, files):
        source = ROOT / name
        if source.is_file():
            target = dest / name
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target)


def apply(tree: Path, mutant: Mutant) -> None:
    path = tree / mutant.file
    text = path.read_text()
    count = text.count(mutant.old)
    if count != 1:
        raise AssertionError(f"{mutant.name}: old string occurs {count} times in {mutant.file}")
    path.write_text(text.replace(mutant.old, mutant.new))


def check_all() -> None:
    """Every mutant's old string occurs exactly once in ROOT's tree."""
    names = [m.name for m in MUTANTS]
    assert len(set(names)) == len(names), "duplicate mutant names"
    for m in MUTANTS:
        count = (ROOT / m.file).read_text().count(m.old)
        assert count == 1, f"{m.name}: old string occurs {count} times in {m.file}"


def environment() -> dict:
    return {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
            "MKL_NUM_THREADS": "1", "PYTHONDONTWRITEBYTECODE": "1", "MPLBACKEND": "Agg"}


def first_failure(junit: Path) -> str | None:
    if not junit.exists():
        return None
    for case in ET.parse(junit).getroot().iter("testcase"):
        if case.find("failure") is not None or case.find("error") is not None:
            module = case.get("classname", "").split(".")
            file = "/".join(p for p in module if p.startswith("test_") or p == "tests")
            where = f"{file}.py" if file else case.get("classname")
            return f"{where}::{case.get('name')}"
    return None


def run_tests(tree: Path, kind: str) -> tuple[str | None, bool, float]:
    first, then = (PHYSICS_TESTS, HARNESS_TESTS) if kind == "physics" else (HARNESS_TESTS, PHYSICS_TESTS)
    order = first + then + OTHER_TESTS
    files = [f"tests/{name}.py" for name in order]
    missing = {p.name[:-3] for p in (tree / "tests").glob("test_*.py")} - set(order)
    files += [f"tests/{name}.py" for name in sorted(missing)]
    junit = tree / "junit.xml"
    start = time.perf_counter()
    try:
        done = subprocess.run([PYTHON, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
                               f"--junitxml={junit}", *files], cwd=tree, env=environment(),
                              capture_output=True, timeout=PYTEST_TIMEOUT)
        failed = first_failure(junit)
        if failed is None and done.returncode not in (0, 5):
            failed = f"pytest exit {done.returncode} (collection/import error)"
    except subprocess.TimeoutExpired:
        failed = f"pytest timeout {PYTEST_TIMEOUT}s"
    physics = failed is not None and any(f"tests/{name}.py" in failed for name in PHYSICS_TESTS)
    return failed, physics, time.perf_counter() - start


def run_group(tree: Path, group: str, out: Path, quick: bool) -> tuple[dict | None, str]:
    """(summary.json, '') or (None, reason) for one group run."""
    try:
        done = subprocess.run([PYTHON, "-m", "crosscheck", group, *(["--quick"] if quick else []),
                               "--workers", "1", "--out", str(out)], cwd=tree, env=environment(),
                              capture_output=True, timeout=GROUP_TIMEOUT)
    except subprocess.TimeoutExpired:
        return None, f"timeout {GROUP_TIMEOUT}s"
    summary = out / "summary.json"
    if done.returncode not in (0, 1) or not summary.exists():
        tail = done.stderr.decode(errors="replace").strip().splitlines()[-1:] or [""]
        return None, f"exit {done.returncode}: {tail[0][:120]}"
    return json.loads(summary.read_text()), ""


def natives(out: Path) -> set:
    """(quantity, status, value) of every native quantity that differs from the committed
    baseline or is not in it: equal sets, equal native results (all others equal the
    baseline's)."""
    path = out / "regressions.csv"
    if not path.exists() or path.stat().st_size == 0:
        return set()
    try:
        frame = pd.read_csv(path)
    except pd.errors.EmptyDataError:
        return set()
    return {(r.quantity, r.status, repr(float(r.now))) for r in frame.itertuples()}


def reference(workdir: Path, given: Path | None, quick: bool) -> dict:
    """The unmutated tree's runs: per group its gate ids, passing gates and natives;
    ``given`` a folder of earlier runs ``out_GROUP`` of the same tree (else run here)."""
    tree = workdir / "reference"
    if given is None:
        tree.mkdir()
        tracked_copy(tree)
    ref = {}
    for group in GROUPS:
        out = given / f"out_{group}" if given else workdir / f"ref_{group}"
        if given:
            summary = json.loads((out / "summary.json").read_text())
        else:
            summary, reason = run_group(tree, group, out, quick)
            if summary is None:
                raise RuntimeError(f"reference run of {group} failed: {reason}")
        ref[group] = {"ids": {c["id"] for c in summary["checks"]},
                      "passing": {c["id"] for c in summary["checks"] if c["status"] == "pass"},
                      "natives": natives(out)}
    return ref


def run_mutant(mutant: Mutant, ref: dict, workdir: Path, quick: bool) -> dict:
    start = time.perf_counter()
    tree = Path(tempfile.mkdtemp(prefix=f"{mutant.name}-", dir=workdir))
    tracked_copy(tree)
    apply(tree, mutant)
    test, physics_test, test_seconds = run_tests(tree, mutant.kind)
    caught, moved, groups_run = None, False, []
    for group in GROUPS:
        out = tree / f"out_{group}"
        summary, reason = run_group(tree, group, out, quick)
        groups_run.append(group)
        if summary is None:
            caught = f"{group}: run failed ({reason})"
            break
        moved = moved or natives(out) != ref[group]["natives"]
        new_fails = [c["id"] for c in summary["checks"]
                     if c["group"] != "baseline" and c["status"] != "pass"
                     and (c["id"] in ref[group]["passing"] or c["id"] not in ref[group]["ids"])]
        if new_fails:
            caught = new_fails[0]
            break
    shutil.rmtree(tree, ignore_errors=True)
    return {"mutant": mutant.name, "module": mutant.module, "kind": mutant.kind,
            "changes_builtin_result": "yes" if (moved or caught) else "no",
            "first_independent_gate": caught or "none",
            "first_test": test or "none",
            "physics_test_caught": "yes" if physics_test else "no",
            "groups_run": ",".join(groups_run),
            "test_seconds": round(test_seconds, 1),
            "seconds": round(time.perf_counter() - start, 1),
            "what": mutant.why}


def write_table(rows: list[dict], out: Path, quick: bool) -> None:
    order = {m.name: i for i, m in enumerate(MUTANTS)}
    frame = pd.DataFrame(sorted(rows, key=lambda r: order.get(r["mutant"], 1e9)))
    frame.to_csv(out / "mutants.csv", index=False)
    physics = frame[(frame.kind == "physics") & (frame.changes_builtin_result == "yes")]
    harness = frame[frame.kind == "harness"]
    lines = ["# Planted mutants: what caught them", "",
             "Written by `bench/mutants.py` (module doc: method). "
             + ("Quick sampling (`crosscheck GROUP --quick`)" if quick else
                "The full sampling of `crosscheck all` (`crosscheck GROUP`)")
             + "; the `baseline` group never counts as a catch.", "",
             f"- physics mutants changing a built-in result caught by an independent gate: "
             f"{(physics.first_independent_gate != 'none').sum()} of {len(physics)}",
             f"- … caught by a purposeful physics test: "
             f"{(physics.physics_test_caught == 'yes').sum()} of {len(physics)}",
             f"- harness-weakening mutants caught by a test: "
             f"{(harness.first_test != 'none').sum()} of {len(harness)}",
             f"- physics mutants changing no built-in result: "
             f"{((frame.kind == 'physics') & (frame.changes_builtin_result == 'no')).sum()}",
             f"- total {frame.seconds.sum():.0f} s of mutant runs", "",
             frame.to_markdown(index=False), ""]
    (out / "mutants.md").write_text("\n".join(lines))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--only", nargs="+", help="run these mutants only (merged into the table)")
    parser.add_argument("--list", action="store_true", help="list the mutants and check their strings")
    parser.add_argument("--out", default=str(ROOT / "bench"))
    parser.add_argument("--reference", help="folder of the unmutated tree's runs out_GROUP "
                                            "(default: run them first)")
    parser.add_argument("--quick", action="store_true", help="the groups' quick sampling")
    args = parser.parse_args()
    check_all()
    if args.list:
        for m in MUTANTS:
            print(f"{m.name:28s} {m.kind:8s} {m.module:32s} {m.why}")
        return 0
    out = Path(args.out)
    chosen = [m for m in MUTANTS if not args.only or m.name in args.only]
    # harness mutants interleaved with the physics ones, so a partial run holds both kinds
    harness = [m for m in chosen if m.kind == "harness"]
    physics = [m for m in chosen if m.kind == "physics"]
    step = max(1, len(physics) // max(1, len(harness)))
    chosen = []
    for k in range(max(len(physics), 1)):
        if k % step == 0 and harness:
            chosen.append(harness.pop(0))
        chosen += physics[k:k + 1]
    chosen += harness
    rows = []
    if args.only and (out / "mutants.csv").exists():
        rows = [r for r in pd.read_csv(out / "mutants.csv").to_dict("records")
                if r["mutant"] not in args.only]
    workdir = Path(tempfile.mkdtemp(prefix="ujfe-mutants-"))
    start = time.perf_counter()
    ref = reference(workdir, Path(args.reference) if args.reference else None, args.quick)
    print(f"reference runs {time.perf_counter() - start:.0f} s", flush=True)
    lock = threading.Lock()

    def one(m: Mutant) -> None:
        row = run_mutant(m, ref, workdir, args.quick)
        with lock:
            rows.append(row)
            write_table(rows, out, args.quick)
            print(f"{row['seconds']:6.0f} s  {m.name:28s} gate={row['first_independent_gate']}  "
                  f"test={row['first_test']}", flush=True)

    with ThreadPoolExecutor(args.jobs) as pool:
        list(pool.map(one, chosen))
    shutil.rmtree(workdir, ignore_errors=True)
    print(f"total {time.perf_counter() - start:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
