"""The harness's gates are as tight as the README says, compare two engines, and run every
check they declare (bench/mutants.py: a loosened tolerance, a frequency gate comparing ujfe
with itself and a group's checks skipped each passed every other test, and every gate)."""
import re
from types import SimpleNamespace

import numpy as np
import pytest

from crosscheck.compare import flexible
from crosscheck.compare.flexible import TrackedModes
from crosscheck.core.group import GroupOptions
from crosscheck.core.records import gate
from crosscheck.groups import analytical, frf, modal


def test_documented_gate_tolerances():
    # README, "Measured figures": frequencies within 1e-3, subspace MAC >= 0.99; Craig–Bampton
    # modes within 0.1 %; FRF peaks against exudyn's eigenfrequencies within 1e-3
    assert flexible.FREQUENCY_TOLERANCE == 1.0e-3
    assert flexible.MAC_MINIMUM == 0.99
    assert frf.CB_TOLERANCE == 1.0e-3
    assert frf.PEAK_TOLERANCE == 1.0e-3


@pytest.mark.parametrize("factor, status", [(0.5, "pass"), (1.5, "fail"), (20.0, "fail")])
def test_a_gate_fails_just_above_its_tolerance(factor, status):
    row = gate("t.rel", "t", "q", "r", 1.0 + factor * 1e-3, 1.0, 1e-3)
    assert row.status == status
    row = gate("t.abs", "t", "q", "r", factor * 1e-6, 0.0, 1e-6, error_kind="abs")
    assert row.status == status


@pytest.mark.parametrize("offset, status", [(0.0, "pass"), (3e-3, "fail")])
def test_the_modal_frequency_gate_compares_exudyn_with_ujfe(offset, status):
    # three levels converging like h⁴; exudyn off by ``offset`` relative on every level
    ujfe = np.array([[10.0 * (1 + 0.01 / h**4) for h in (1, 2, 4)]])
    ones = np.ones_like(ujfe)
    tracked = TrackedModes(ujfe, ujfe * (1.0 + offset), ones, ones, ones)
    levels = [SimpleNamespace(level=h) for h in (1, 2, 4)]
    checks = flexible.mode_rows(modal.NAME, "case1", tracked, levels)[0]
    frequency = next(c for c in checks if c.id == "modal.case1.exudyn.mode01")
    assert frequency.status == status


def test_the_analytical_group_runs_every_check_it_declares():
    ids = [c.id for c in analytical.run(GroupOptions(quick=True)).checks]
    for pattern, _ in analytical.CHECKS:
        for part in pattern.split(" / "):
            part = part if part.startswith("analytical.") else f"analytical.{part}"
            regex = (re.escape(part).replace("modeN", r"mode\d+").replace("caseN", r"case\d+")
                     .replace("CASE", r".+")
                     .replace(r"\.\*", r"\..+"))
            assert any(re.fullmatch(regex, i) for i in ids), f"no row for {part}"


@pytest.mark.parametrize("offset, status", [(0.0, "pass"), (1e-6, "fail")])
def test_the_kinematics_gate_reads_pinocchio_not_the_closed_form(monkeypatch, offset, status):
    from dataclasses import replace

    from crosscheck.engines import kinematics_pinocchio
    from crosscheck.groups import kinematics
    solve = kinematics_pinocchio.sweep
    monkeypatch.setattr(kinematics_pinocchio, "sweep",
                        lambda alpha, psi: (lambda s: replace(s, theta=s.theta + offset))(solve(alpha, psi)))
    checks = kinematics._pinocchio_checks(20.0, kinematics._pinocchio_samples(20.0, kinematics.QUICK))
    assert next(c for c in checks if c.id.endswith("pinocchio.theta")).status == status
