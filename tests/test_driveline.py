"""Drive lines of several Cardan joints: geometry, mesh, zero modes, substructures,
kinematics of the chain, case files and bad input."""
import math
from dataclasses import replace

import numpy as np
import pytest

import ujfe
from ujfe.analysis.substructure import split_joint
from ujfe.drive.chain import JointChain
from ujfe.drive.floquet import unstable_bands
from ujfe.errors import InputError
from ujfe.fe.sections import Material
from ujfe.joint import kinematics as kin
from ujfe.joint.cases import CASES_DIR
from ujfe.joint.driveline import DriveJoint, DriveLineParameters, DriveShaft, joint_geometry

LINES = {"z": "propshaft-z", "w": "propshaft-w",
         "unequal": str(CASES_DIR / "drivelines" / "propshaft-unequal.toml"),
         "out_of_phase": str(CASES_DIR / "drivelines" / "propshaft-out-of-phase.toml"),
         "3d": str(CASES_DIR / "drivelines" / "propshaft-3d.toml")}
PHI = np.linspace(0.0, 2.0 * math.pi, 721)


def line(*bends_planes_phases, n_shafts=None):
    joints = tuple(DriveJoint(b, g, d) for b, g, d in bends_planes_phases)
    return DriveLineParameters(joints=joints, shafts=(DriveShaft(),) * (len(joints) + 1))


@pytest.mark.parametrize("key", sorted(LINES))
def test_two_zero_modes_per_joint_with_a_free_output(key):
    model = ujfe.load_case(LINES[key])
    assert model.zero_mode_count == 4
    f = model.modal(8).frequencies_hz
    assert np.all(f[:4] == 0.0) and f[4] > 1.0


def test_three_joints_six_zero_modes_and_a_clamped_output_none():
    p = line((10.0, 0.0, 0.0), (10.0, 180.0, 0.0), (5.0, 90.0, 30.0))
    assert ujfe.Model(p).zero_mode_count == 6
    omega2 = ujfe.Model(p).modal(8).omega2
    assert np.all(np.abs(omega2[:6]) < 1e-6 * omega2[6])
    # both ends clamped the line cannot turn; only the crosses could, and their pins are held
    assert ujfe.Model(replace(p, output_end="clamped")).zero_mode_count == 0


def test_every_joint_is_a_substructure_and_the_split_is_exact():
    model = ujfe.load_case("propshaft-z")
    assert [s.name for s in model.mesh.substructures] == ["joint1", "joint2"]
    split = split_joint(model, "joint2")
    assert split.labels[0] == "shaft1.end.ux" and split.labels[6] == "shaft2.start.ux"
    K = (split.K_joint + split.K_shafts - model.K_reduced)
    assert abs(K).max() <= 1e-12 * abs(model.K_reduced).max()
    with pytest.raises(InputError, match="^joint: one of joint1, joint2, got 'joint'$"):
        split_joint(model, "joint")


def test_each_joint_has_the_one_joint_mesh_mass():
    """Same mesh code: each joint of the line weighs what case1's joint weighs (a yoke part
    and a pin part of the same sections and lengths), whatever its orientation."""
    def joint_mass(model, name):
        mesh = model.mesh
        elements = next(s for s in mesh.substructures if s.name == name).elements
        return float(np.sum((mesh.props.rho * mesh.props.A * mesh.lengths)[elements]))
    one = joint_mass(ujfe.load_case("case1"), "joint")
    model = ujfe.load_case(LINES["3d"])
    for name in ("joint1", "joint2"):
        assert joint_mass(model, name) == pytest.approx(one, rel=1e-14)
    assert model.mesh.named["joint2.cross_centre"] in range(len(model.mesh.nodes))


@pytest.mark.parametrize("key", ["z", "w", "3d", "unequal", "out_of_phase"])
def test_mesh_pins_sit_where_the_chain_relation_puts_them(key):
    """At φ = 0 joint i's pin 1, read in its bend frame, is at ψ_i = θ_{i−1}(0) + c_i (mod π)."""
    p = ujfe.read_case(LINES[key])
    theta = np.array(0.0)
    for j, g, beta, c in zip(p.joints, joint_geometry(p), p.bends, p.phases):
        a, b, pin1 = g["input_axis"], g["output_axis"], g["pin1"]
        assert abs(pin1 @ a) < 1e-15 and abs(g["pin2"] @ pin1) < 1e-15 and abs(g["pin2"] @ b) < 1e-15
        assert math.degrees(math.acos(np.clip(a @ b, -1, 1))) == pytest.approx(j.bend_deg, abs=1e-12)
        z = (b - math.cos(beta) * a) / math.sin(beta)
        psi = math.atan2(-(pin1 @ np.cross(z, a)), pin1 @ z)
        expected = float(theta) + c
        assert math.remainder(psi - expected, math.pi) == pytest.approx(0.0, abs=1e-13)
        theta = kin.output_angle(theta + c, beta) - c


@pytest.mark.parametrize("key", ["z", "w", "3d"])
def test_equal_angles_and_compensating_yokes_turn_at_constant_velocity(key):
    p = ujfe.read_case(LINES[key])
    ratio = kin.chain_speed_ratio(PHI, p.bends, p.phases)
    assert np.max(np.abs(ratio - 1.0)) < 5e-15
    delta = kin.chain_output_angle(PHI, p.bends, p.phases) - PHI
    assert np.max(np.abs(delta - delta[0])) < 5e-15


def test_3d_line_without_compensation_fluctuates():
    p = line((10.0, 0.0, 0.0), (10.0, 60.0, 0.0))
    ratio = kin.chain_speed_ratio(PHI, p.bends, p.phases)
    assert ratio.max() - ratio.min() > 0.01


def test_unequal_angles_are_one_joint_at_the_equivalent_angle():
    b1, b2 = math.radians(10.0), math.radians(5.0)
    p = ujfe.read_case(LINES["unequal"])
    exact = kin.equivalent_bend_angle(b1, b2)
    assert math.cos(exact) == pytest.approx(math.cos(b1) / math.cos(b2), rel=1e-15)
    ratio = kin.chain_speed_ratio(PHI, p.bends, p.phases)
    np.testing.assert_allclose(ratio, kin.speed_ratio(PHI, exact), rtol=2e-15)
    approx = kin.approximate_equivalent_bend_angle(b1, b2)
    assert approx == pytest.approx(math.sqrt(b1**2 - b2**2))
    assert -2e-3 < (approx - exact) / exact < -1e-3   # the small-angle form, 0.13 % low at 10°/5°


def test_out_of_phase_yokes_add_the_fluctuations():
    beta = math.radians(10.0)
    p = ujfe.read_case(LINES["out_of_phase"])
    ratio = kin.chain_speed_ratio(PHI, p.bends, p.phases)
    assert ratio.max() == pytest.approx(1.0 / math.cos(beta) ** 2, rel=1e-14)
    assert ratio.min() == pytest.approx(math.cos(beta) ** 2, rel=1e-14)


def test_turning_drive_in_phase_has_no_band_and_out_of_phase_a_wider_one():
    beta = math.radians(20.0)
    z = JointChain.of_driveline(line((20.0, 0.0, 0.0), (20.0, 180.0, 0.0)))
    assert unstable_bands(z, scan=201) == []
    single = unstable_bands(JointChain.single(beta), scan=201)
    out = unstable_bands(JointChain.of_driveline(line((20.0, 0.0, 0.0), (20.0, 180.0, 90.0))), scan=201)
    width = {name: max(b.r_high - b.r_low for b in bands) for name, bands in
             (("single", single), ("out", out))}
    assert width["out"] > 1.5 * width["single"]


@pytest.mark.parametrize("change, message", [
    ({"joints": (DriveJoint(),)},
     "joints: two or more [[joints]] tables (one joint: the one-joint schema), got 1"),
    ({"shafts": (DriveShaft(),) * 2}, "shafts: 3 [[shafts]] tables (one more than joints), got 2"),
    ({"joints": (DriveJoint(), DriveJoint(bend_deg=95.0))},
     "joints[2].bend_deg: a finite number in [0, 90) [deg], got 95.0"),
    ({"joints": (DriveJoint(), DriveJoint(cross_pin_elements=3))},
     "joints[2].cross_pin_elements: an even integer >= 2, got 3"),
    ({"shafts": (DriveShaft(), DriveShaft(diameter=0.06), DriveShaft())},
     "joints[1].cross_pin_length: must exceed the diameters of the shafts it joins (0.06 m), got 0.05"),
    ({"output_end": "glued"}, "supports.output_end: one of free, clamped, pinned, elastic, got 'glued'"),
    # the one-joint case's documented ranges hold for a drive line's supports and material too
    ({"output_end": "elastic", "bearing_stiffness": (1e14,) * 6},
     "supports.bearing_stiffness: a finite number in [0, 1e+13] (kx ky kz [N/m], krx kry krz "
     "[N m/rad]), got 100000000000000.0"),
    ({"material": Material(1e3, 7850.0, 0.3)},
     "material.E: a finite number in [1e+06, 1e+13] [Pa], got 1000.0"),
])
def test_bad_input_is_one_line(change, message):
    with pytest.raises(InputError) as info:
        replace(DriveLineParameters(), **change)
    assert str(info.value) == message


def test_case_file_unknown_key_and_hashable(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[[shafts]]\n[[shafts]]\n[[shafts]]\n[[joints]]\n[[joints]]\nbend = 3\n")
    with pytest.raises(InputError, match=r"^joints\[2\]\.bend: unknown key; allowed: bend_deg, "):
        ujfe.read_case(path)
    p = ujfe.read_case("propshaft-w")
    assert hash(p) == hash(ujfe.read_case("propshaft-w")) and p.refined(2).shafts[0].elements == 10


def test_the_quick_group_passes_and_moves_no_baseline_quantity(tmp_path):
    """--quick samples less, never differently: every gate passes and what it computes as a
    native quantity is the full run's (its Richardson ladder once had two levels only, and
    its sampled extremes depended on the grid)."""
    import json

    from crosscheck.__main__ import main as crosscheck_main
    out = tmp_path / "quick"
    assert crosscheck_main(["driveline", "--quick", "--out", str(out)]) == 0
    checks = json.loads((out / "summary.json").read_text())["checks"]
    assert {c["status"] for c in checks} == {"pass"}
    assert "driveline.propshaft-z.mechanism_count.exudyn" in {c["id"] for c in checks}
