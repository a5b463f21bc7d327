"""Physics of the turning drive (ujfe.drive): each test fails if the physics is wrong."""
import argparse
import json
import math

import numpy as np
import pytest

from ujfe.cli import drive as cli
from ujfe.drive import (
    JointChain,
    continue_branches,
    cross_moment,
    damping_threshold,
    damping_threshold_estimate,
    drive_from_case,
    frozen_frequency,
    monodromy_about,
    monodromy_det_constant_ratio,
    output_torque,
    output_torque_extremes,
    principal_band_estimate,
    refine_edges,
    secondary_couples,
    stability_chart,
    steady_state,
    unstable_bands,
)
from ujfe.errors import InputError
from ujfe.joint.kinematics import speed_ratio

PHI = np.linspace(0.0, 2.0 * np.pi, 37)
BETA20 = np.radians(20.0)


def test_chain_ratio_derivatives_and_single_joint_kinematics():
    chain = JointChain((BETA20, np.radians(12.0)), (0.3, 1.1))
    G, G1, G2 = chain.ratio(PHI)
    h = 1e-5
    assert np.allclose((chain.output_angle(PHI + h) - chain.output_angle(PHI - h)) / (2 * h), G, atol=1e-9)
    assert np.allclose((chain.ratio(PHI + h)[0] - chain.ratio(PHI - h)[0]) / (2 * h), G1, atol=1e-8)
    assert np.allclose((chain.ratio(PHI + h)[1] - chain.ratio(PHI - h)[1]) / (2 * h), G2, atol=1e-7)
    assert np.allclose(JointChain.single(BETA20).ratio(PHI)[0], speed_ratio(PHI, BETA20), rtol=1e-15)


def test_two_joints_in_plane():
    chain = JointChain.in_plane(BETA20, np.radians(8.0))
    phi = PHI[np.abs(np.cos(PHI)) > 0.1]
    assert np.allclose(np.tan(chain.output_angle(phi)),
                       np.tan(phi) * np.cos(np.radians(8.0)) / np.cos(BETA20), rtol=1e-12)
    cv = JointChain.in_plane(BETA20, BETA20)
    assert np.max(np.abs(cv.ratio(PHI)[0] - 1.0)) < 1e-14
    assert np.max(np.abs(cv.output_angle(PHI) - PHI)) < 1e-14


def test_beta_zero_has_no_band_and_unit_multipliers():
    r = np.linspace(0.3, 1.6, 131)
    res = steady_state(JointChain.single(0.0), r, 0.0)
    assert np.max(np.abs(np.abs(res.multipliers) - 1.0)) < 1e-10
    assert np.max(stability_chart(JointChain.single(0.0), r, [0.0], 0.05)) <= 1.0 + 1e-12


def test_det_monodromy_undamped_is_one_and_damped_is_analytic():
    r = np.linspace(0.3, 1.6, 53)
    res = steady_state(JointChain.single(BETA20), r, 0.0, record=True)
    ok = res.converged
    assert np.max(np.abs(res.det[ok] - 1.0)) < 1e-10
    zeta = 0.04
    damped = steady_state(JointChain.single(BETA20), r, zeta, steps=192, record=True)
    tau = np.linspace(0.0, np.pi, 193)[:, None]
    G = JointChain.single(BETA20).ratio(tau + damped.twist)[0]
    integrand = 1.0 / G**2
    integral = np.sum(0.5 * (integrand[1:] + integrand[:-1]), axis=0) * (np.pi / 192)
    assert np.allclose(damped.det, np.exp(-2.0 * zeta / r * integral), rtol=1e-6)
    cv = steady_state(JointChain.in_plane(BETA20, BETA20), r, zeta)
    assert np.allclose(cv.det, monodromy_det_constant_ratio(r, zeta), rtol=1e-10)


def test_constant_velocity_chain_has_no_band():
    assert unstable_bands(JointChain.in_plane(BETA20, BETA20), 0.0, scan=401) == []


def test_principal_band_edges_converge_with_period_steps():
    chain = JointChain.single(BETA20)
    edges = [refine_edges(chain, [0.95, 1.05], [0.99, 1.01], steps=n, tol=1e-10) for n in (24, 48, 96)]
    d1, d2 = np.abs(edges[1] - edges[0]), np.abs(edges[2] - edges[1])
    assert np.all(d2 < d1 / 10.0)          # RK4: about 16× per halving
    assert np.all(d2 < 1e-6)


def test_small_angle_principal_band_estimate_error_is_fourth_order():
    errors = []
    for deg in (4.0, 8.0, 16.0):
        beta = np.radians(deg)
        estimate = np.array(principal_band_estimate(beta))
        lo, hi = estimate[0] - 0.3 * beta**2, estimate[1] + 0.3 * beta**2
        exact = refine_edges(JointChain.single(beta), [lo, hi], [1.0, 1.0], steps=96, tol=1e-11)
        errors.append(np.abs(exact - estimate))
    order = np.log2(errors[1] / errors[0]), np.log2(errors[2] / errors[1])
    assert np.all(np.abs(np.array(order) - 4.0) < 0.6), order


def test_linearising_about_constant_speed_moves_the_band():
    """The true orbit matters: about φ = Ωt the edge at β = 20° is off by ~1 % (REFERENCE §6)."""
    chain = JointChain.single(BETA20)
    edge = refine_edges(chain, [0.95], [0.99])[0]
    true = steady_state(chain, np.array([edge]), 0.0).instability[0]
    wrong = monodromy_about(chain, np.array([edge]), 0.0, 0.0, 0.0)[0]
    assert abs(true) < 1e-5 and abs(abs(np.trace(wrong)) - 2.0) > 5e-4
    bands = unstable_bands(chain, 0.0, 0.9, 1.1, scan=201)
    assert bands[0].kind == "principal" and abs(bands[0].r_low - edge) < 1e-6


def test_damping_threshold_matches_small_angle_estimate():
    beta = np.radians(10.0)
    band = unstable_bands(JointChain.single(beta), 0.0, 0.9, 1.1, scan=201)[0]
    zeta = damping_threshold(JointChain.single(beta), band, tol=1e-6)
    assert abs(zeta / damping_threshold_estimate(beta) - 1.0) < 0.02


def test_frozen_frequency_and_loads_identities():
    assert np.isclose(frozen_frequency(4.0, 1.0, 1.0, 1.0), math.sqrt(8.0))
    assert np.isclose(frozen_frequency(4.0, 1.0, 1.0, 2.0), math.sqrt(4.0 * 1.25))
    phi = np.radians([0.0, 17.0, 45.0, 90.0, 133.0])
    vec = cross_moment(phi, BETA20, 10.0)
    assert np.allclose(vec["output_torque"], output_torque(phi, BETA20, 10.0), rtol=1e-12)
    m_in, m_out = secondary_couples(phi, BETA20, 10.0)
    assert np.allclose(vec["input_bending"], m_in, atol=1e-12)
    assert np.allclose(vec["output_bending"], m_out, atol=1e-12)
    assert np.allclose(np.cross(vec["moment"], vec["n"]), 0.0, atol=1e-12)   # M along n
    t2 = output_torque(np.linspace(0, np.pi, 721), BETA20, 10.0)
    assert np.allclose([t2.min(), t2.max()], output_torque_extremes(BETA20, 10.0), rtol=1e-12)
    assert np.isclose(m_in[3], 10.0 * np.tan(BETA20)) and np.isclose(m_out[0], 10.0 * np.sin(BETA20))


def test_fe_parameters():
    drive = drive_from_case("case1", 20.0, load_inertia=0.01)
    s = drive.source
    assert 0.0 < s["joint_compliance"] < 0.1 / s["k_shafts"]   # joint: small, positive compliance
    assert np.isclose(drive.stiffness, 1.0 / (1.0 / s["k_shafts"] + s["joint_compliance"]))
    rho_J = 7850.0 * math.pi * 0.010**4 / 32.0   # output shaft alone, 1 m
    assert rho_J < s["fe_inertia"] < 10.0 * rho_J
    assert np.isclose(drive.omega_n, math.sqrt(drive.stiffness / (0.01 + s["fe_inertia"])))


def _run(*argv):
    parser = argparse.ArgumentParser()
    cli.add_parser(parser.add_subparsers())
    return cli.run(parser.parse_args(["drive", *argv]))


def test_cli_json_bands(capsys):
    assert _run("--J", "0.01", "--k", "36", "--beta", "20", "--bands", "--rmin", "0.9",
                "--format", "json") == 0
    out = json.loads(capsys.readouterr().out)
    assert np.isclose(out["omega_n"], 60.0)
    assert [b["kind"] for b in out["bands"]] == ["principal"]
    assert set(out["bands"][0]) == {"kind", "r_low", "r_high", "ends", "branch"}
    assert out["bands"][0]["ends"] == ["floquet", "floquet"]


def test_secondary_band_follows_the_orbit_and_names_where_none_is_found():
    """At β = 20° the harmonic start jumps between coexisting orbits near r = 1/2 and fails on
    a small interval (it once split the band in three at convergence failures); continued
    from each side the orbit loses stability at a Floquet edge and ends at a fold."""
    chain = JointChain.single(BETA20)
    scanned = steady_state(chain, np.linspace(0.49, 0.51, 81), 0.0)
    assert not scanned.converged.all()                    # the failure the fix is about
    bands = unstable_bands(chain, 0.0, 0.45, 0.55)
    assert [(b.branch, b.ends) for b in bands] == [("run-down", ("no orbit", "floquet")),
                                                 ("run-up", ("floquet", "no orbit"))]
    assert all(b.kind == "secondary" for b in bands)
    down, up = bands
    assert up.r_low > 0.51 and down.r_high < 0.49        # both sides of 1/2: stable through it
    # a "floquet" end is a sign change of the instability along the branch, a "no orbit"
    # end is where continuation stops (no orbit within 1e-5 beyond it)
    branches = continue_branches(chain, ((0.485, 0.515), (0.515, 0.485)), 0.0)
    for branch, edge in ((branches[0], up.r_low), (branches[1], down.r_high)):
        before, after = branch.r < edge, branch.r > edge
        assert branch.instability[before if branch is branches[0] else after].max() < 0.0
        assert branch.instability[after if branch is branches[0] else before].min() > 0.0
    assert abs(branches[0].r[-1] - up.r_high) < 1e-12 and branches[0].ended
    assert abs(branches[1].r[-1] - down.r_low) < 1e-12 and branches[1].ended
    beyond = steady_state(chain, np.array([up.r_high + 1e-5]), 0.0,
                          guess=(branches[0].x0[-1], branches[0].v0[-1]), max_iter=6)
    assert not beyond.converged[0]


def test_no_orbit_is_reported_and_is_never_a_band_edge(monkeypatch):
    """Where Newton fails on a scan the interval is its own kind, the bands beside it end
    there as "no orbit", and no Floquet edge is refined into it."""
    import ujfe.drive.floquet as floquet
    real = floquet.steady_state

    def failing(chain, r, *args, **kwargs):       # no orbit converges for 1.00 <= r <= 1.01
        res = real(chain, r, *args, **kwargs)
        bad = (np.asarray(r) >= 1.0) & (np.asarray(r) <= 1.01)
        if not bad.any():
            return res
        return floquet.FloquetResult(np.where(bad, np.nan, res.x0), np.where(bad, np.nan, res.v0),
                                     np.where(bad[..., None, None], np.nan, res.monodromy),
                                     res.converged & ~bad)
    monkeypatch.setattr(floquet, "steady_state", failing)
    bands = unstable_bands(JointChain.single(BETA20), 0.0, 0.9, 1.1, scan=201)
    assert [b.kind for b in bands] == ["principal", "no orbit", "principal"]
    assert bands[0].ends == ("floquet", "no orbit") and bands[2].ends == ("no orbit", "floquet")
    assert bands[1].r_low >= 1.0 and bands[1].r_high <= 1.01


@pytest.mark.parametrize("argv, message", [
    (("--J", "1", "--k", "1", "--beta", "90"), "beta: a bend angle in [0, 90) degrees, got 90"),
    (("--J", "-1", "--k", "1"), "J: a finite number > 0, got -1"),
    (("--J", "1", "--k", "0"), "k: a finite number > 0, got 0"),
    (("--J", "1", "--k", "nan"), "k: a finite number > 0, got nan"),
    (("--J", "abc", "--k", "1"), "J: a finite number > 0, got 'abc'"),
    (("--J", "1", "--k", "1", "--zeta", "-0.1"), "zeta: a finite number >= 0, got -0.1"),
])
def test_cli_input_errors(argv, message):
    with pytest.raises(InputError) as err:
        _run(*argv)
    assert str(err.value) == message


def test_speed_must_be_positive():
    drive = drive_from_case("case1", 10.0, load_inertia=0.01)
    with pytest.raises(InputError, match=r"^speed: a finite number > 0, got 0$"):
        drive.speed_ratio(0)


def test_case_outputs_are_dataframes_and_labelled_figures(tmp_path):
    """CASE form: every table leaves as a CSV with a header, every figure states the zero of
    φ, labels both axes with units and has a legend."""
    import pandas as pd

    from ujfe.drive.plots import ZERO_NOTE
    assert _run("case1", "--J", "0.01", "--beta", "20", "--rmin", "0.9", "--rmax", "1.1",
                "--out", str(tmp_path), "--format", "json") == 0
    for name, columns in (("chart", {"beta_deg", "r", "max_modulus"}),
                          ("bands", {"order", "kind", "r_low", "r_high", "ends", "branch"}),
                          ("response", {"phi1_deg", "twist", "shaft_torque"}),
                          ("forced", {"r", "amplitude"}),
                          ("loads", {"phi1_deg", "output_torque", "input_couple", "output_couple"})):
        table = pd.read_csv(tmp_path / f"{name}.csv")
        assert columns <= set(table.columns) and len(table) > 0, name
    assert (tmp_path / "chart.png").stat().st_size > 0
    from ujfe.drive import Drive
    from ujfe.drive.results import outputs
    chain = JointChain.single(BETA20)
    bands = unstable_bands(chain, 0.0, 0.9, 1.1, scan=101)
    _, figures = outputs(Drive(1.0, 100.0, chain), chain, 0.0, 0.9, 1.1, bands, 20.0, 0.5, 1.0, 0.1)
    for name, fig in figures.items():
        ax = fig.axes[0]
        assert ZERO_NOTE in ax.get_title(), name
        assert "[" in ax.get_xlabel() and "[" in ax.get_ylabel(), name
        assert ax.get_legend() is not None, name


def test_case_form_refuses_a_bad_out_before_any_work_and_writes_its_files_as_one_set(
        cli, tmp_path, monkeypatch):
    """``--out`` naming a file: one line, exit 2, the file untouched. A failure while
    writing (the fourth figure, say) leaves no table or figure of the run behind."""
    occupied = tmp_path / "occupied"
    occupied.write_text("keep")
    argv = ("drive", "case1", "--J", "0.01", "--rmin", "0.9", "--rmax", "1.1")
    assert cli(*argv, "--out", str(occupied)) == (
        2, "", f"out: a directory for the drive's CSV tables and PNG figures, got "
               f"'{occupied}'\n")
    assert occupied.read_text() == "keep"
    from matplotlib.figure import Figure
    real, calls = Figure.savefig, []

    def failing(self, *args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        return real(self, *args, **kwargs)
    monkeypatch.setattr(Figure, "savefig", failing)
    out = tmp_path / "run"
    code, _, err = cli(*argv, "--out", str(out))
    assert code == 2 and err.endswith("(No space left on device)\n")
    assert list(out.iterdir()) == []
