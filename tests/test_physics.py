"""Purposeful physics tests: each one fails for one named wrong modelling choice.

The reference values are written here from the textbook formulas (Cowper's shear
coefficients, Saint-Venant torsion of a bar, consistent-mass error of linear elements,
Rayleigh's two-mode fit), not read back from ujfe's own section data, so that a wrong choice
in ujfe cannot cancel against itself.
"""
from dataclasses import replace

import numpy as np
import pytest

import ujfe
from ujfe.analysis.damping import rayleigh_coefficients
from ujfe.analysis.references import (
    CLAMPED_END,
    PINNED_ENDS,
    clamped_free_bar_hz,
    nearest,
    straight_beam_modes,
    timoshenko_pinned_hz,
)
from ujfe.analysis.substructure import split_joint
from ujfe.fe.sections import rectangle, rectangle_torsion_constant, solid_circle

E, NU, RHO = 2.0e11, 0.3, 7850.0
G = E / (2 * (1 + NU))


def hz(omega2):
    return np.sqrt(np.clip(omega2, 0, None)) / (2 * np.pi)


def richardson_timoshenko(section, length):
    """Lowest three bending frequencies about local z of a pinned–pinned Timoshenko beam,
    Richardson-extrapolated from 60 and 120 elements (φ ∝ 1/h² makes the error h²)."""
    def bending(n, exact):
        return nearest(hz(straight_beam_modes(section, E, NU, RHO, length, n, PINNED_ENDS,
                                              "timoshenko", n_modes=20)), exact)
    guess = timoshenko_pinned_hz(3, E, G, RHO, section, length)
    coarse, fine = bending(60, guess), bending(120, guess)
    return fine + (fine - coarse) / 3


@pytest.mark.parametrize("section, cowper", [
    (solid_circle(0.1, NU), 6 * (1 + NU) / (7 + 6 * NU)),              # 0.886
    (rectangle(0.1, 0.1, NU), 10 * (1 + NU) / (12 + 11 * NU)),          # 0.850
])
def test_shear_coefficient_in_use_is_cowpers(section, cowper):
    """L/d = 5 pinned–pinned: shear lowers mode 3 by ~10 %, so κ = 5/6 (circle: −6 %) or
    κ = 1 moves it by 0.3–1 %, far above the 1e-6 the extrapolation resolves."""
    exact = timoshenko_pinned_hz(3, E, G, RHO, replace(section, kappa_y=cowper), 0.5)
    np.testing.assert_allclose(richardson_timoshenko(section, 0.5), exact, rtol=1e-6)
    for wrong in (5 / 6, 1.0):
        other = timoshenko_pinned_hz(3, E, G, RHO, replace(section, kappa_y=wrong), 0.5)
        assert np.max(np.abs(other / exact - 1)) > 1e-3           # the test can tell them apart


def test_torsional_inertia_is_the_polar_moment_not_the_torsion_constant():
    """Clamped–free 20 × 10 mm bar: f_n = (2n − 1)/(4L) √(G J / (ρ I_p)), I_p = Iy + Iz; with ρJ as
    the torsional inertia the frequencies come out √(I_p/J) = 1.26× too high. 80 linear
    elements with consistent mass are (kh)²/24 high, which is taken out; the next term,
    O((kh)⁴), leaves 5e-8 on mode 3."""
    width, height, length, n_el = 0.02, 0.01, 1.0, 80
    section = rectangle(width, height, NU)
    J = rectangle_torsion_constant(width, height)
    polar = width * height * (width**2 + height**2) / 12
    exact = clamped_free_bar_hz(3, G * J / polar, RHO, length)
    assert np.sqrt(polar / J) > 1.2                                 # the two choices differ
    f = hz(straight_beam_modes(section, E, NU, RHO, length, n_el, CLAMPED_END, "timoshenko",
                               n_modes=60))
    kh = (2 * np.arange(1, 4) - 1) * np.pi / 2 / n_el
    np.testing.assert_allclose(nearest(f, exact) / (1 + kh**2 / 24), exact, rtol=1e-6)


def test_axial_mass_is_consistent_at_the_mesh_error_level():
    """Clamped–free bar, 40 linear elements: consistent mass puts the axial modes above the
    exact ones by (kh)²/24 (mode 1: 1.6e-4 … mode 3: 1.5e-3); lumped mass puts them below by
    about as much. The observed error must be that term to 1 %."""
    n_el, length = 40, 1.0
    shaft = solid_circle(0.01, NU)
    exact = clamped_free_bar_hz(3, E, RHO, length)
    f = hz(straight_beam_modes(shaft, E, NU, RHO, length, n_el, CLAMPED_END, "euler-bernoulli",
                               rotary_inertia=False))
    kh = (2 * np.arange(1, 4) - 1) * np.pi / 2 / n_el
    np.testing.assert_allclose((nearest(f, exact) / exact - 1) / (kh**2 / 24), 1.0, rtol=0.01)


def test_rayleigh_coefficients_fit_both_modes():
    """ζ(ω) = a/(2ω) + bω/2 must equal ζ at both frequencies; a [1/s] and b [s] swapped
    give ζ off by orders of magnitude."""
    f1, f2, zeta = 3.0, 150.0, 0.02
    a, b = rayleigh_coefficients(f1, f2, zeta)
    w = 2 * np.pi * np.array([f1, f2])
    np.testing.assert_allclose(a / (2 * w) + b * w / 2, zeta, rtol=1e-14)
    middle = 2 * np.pi * np.sqrt(f1 * f2)                        # ζ dips between the two
    assert a / (2 * middle) + b * middle / 2 < zeta


SUPPORTS = [("clamped", "free"), ("pinned", "pinned"), ("elastic", "elastic"),
            ("clamped", "elastic"), ("free", "clamped"), ("elastic", "pinned")]


@pytest.mark.parametrize("input_end, output_end", SUPPORTS)
def test_joint_split_is_exact_for_every_support_kind(input_end, output_end):
    """K_joint + K_shafts = K and M_joint + M_shafts = M to round-off with clamped, pinned,
    elastic and free ends; the bearing springs (1e5 N/m, 10 N m/rad, far above the round-off
    of K's ~1e10 N/m entries) belong to the shafts' part."""
    model = ujfe.load_case("case1", input_end=input_end, output_end=output_end,
                           bearing_stiffness=(1e5, 1e5, 1e5, 10.0, 10.0, 10.0))
    split = split_joint(model)
    for part_sum, full in ((split.K_joint + split.K_shafts, model.K_reduced),
                           (split.M_joint + split.M_shafts, model.M_reduced)):
        assert abs(part_sum - full).max() <= 1e-14 * abs(full).max()


def test_modal_omega_is_the_rayleigh_quotient_of_each_shape():
    """ω_r [rad/s] of ``ModalResult.omega`` against φ_rᵀ K φ_r / φ_rᵀ M φ_r of its own shapes
    (and f = ω / 2π): a wrong factor in any of ω², ω, f shows."""
    model = ujfe.load_case("case1")
    modes = model.modal(12)
    phi = modes.vectors[:, model.zero_mode_count:]
    quotient = np.einsum("ir,ir->r", phi, model.K_reduced @ phi) / np.einsum(
        "ir,ir->r", phi, model.M_reduced @ phi)
    omega = modes.omega[model.zero_mode_count:]
    # case1's ill-conditioned matrices leave the quotient 5e-9 off (measured), a factor 2 is not
    assert np.allclose(omega, np.sqrt(quotient), rtol=1e-6)
    assert np.allclose(modes.frequencies_hz[model.zero_mode_count:], np.sqrt(quotient) / (2 * np.pi),
                       rtol=1e-6)


def _integrate_drive(drive, state, seconds):
    from scipy.integrate import solve_ivp

    def rhs(_, y):
        return [y[2], y[3], *drive.accelerations(*y)]
    t = np.linspace(0.0, seconds, 400)
    return solve_ivp(rhs, (0.0, seconds), state, t_eval=t, method="DOP853",
                     rtol=1e-12, atol=1e-14).y


def test_free_drive_conserves_its_energy():
    """Two free inertias through a shaft and two joints, no damping, no torque (issue 13's
    layout (b)): T + V = ½ J_d θ̇_d² + ½ J_L (G φ̇)² + ½ k (φ − θ_d)² is constant. A wrong
    velocity-squared term of the chain (J_L G G′ φ̇²) pumps energy in and out each turn."""
    from ujfe.drive.chain import JointChain
    from ujfe.drive.model import Drive

    chain = JointChain((np.radians(30.0), np.radians(20.0)), (0.0, np.radians(40.0)))
    drive = Drive(load_inertia=2.0, stiffness=5.0e3, chain=chain, driver_inertia=3.0)
    theta_d, phi, rate_d, rate_phi = _integrate_drive(drive, [0.0, 0.01, 60.0, 55.0], 1.0)
    G = chain.ratio(phi)[0]
    energy = (0.5 * 3.0 * rate_d**2 + 0.5 * 2.0 * (G * rate_phi) ** 2
              + 0.5 * 5.0e3 * (phi - theta_d) ** 2)
    assert np.ptp(energy) / energy[0] < 1e-9


def test_drive_damping_ratio_and_frequency_are_the_damped_oscillators():
    """β = 0 (G ≡ 1), constant-speed driver: the shaft's twist x = φ − Ωt obeys
    J x″ + c x′ + k x = 0, x(0) = x₀, x′(0) = 0, whose closed form with ζ = c / 2√(kJ) and
    ω_n = √(k/J) the simulated twist must follow."""
    from ujfe.drive.chain import JointChain
    from ujfe.drive.model import Drive

    J, k, c, x0 = 0.5, 2.0e4, 8.0, 1e-3
    drive = Drive(load_inertia=J, stiffness=k, chain=JointChain.single(0.0), damping=c)
    zeta, wn = c / (2.0 * np.sqrt(k * J)), np.sqrt(k / J)
    assert drive.zeta == pytest.approx(zeta, rel=1e-12)
    assert drive.omega_n == pytest.approx(wn, rel=1e-12)
    t = np.linspace(0.0, 0.2, 500)
    x = drive.simulate(t, speed=30.0, twist=x0)["twist"]
    wd = wn * np.sqrt(1.0 - zeta**2)
    exact = x0 * np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * t))
    assert np.max(np.abs(x - exact)) < 1e-7 * x0


def test_every_part_gets_its_own_section_and_material():
    """A joint whose five parts all differ (shaft diameters and bores, a 10 x 20 mm yoke,
    materials): ujfe's per-element A, Iy, Iz, E, G, ρ against the reference layout's, derived
    from the case parameters by sectionproperties (exact for these polygons to round-off), so
    a part that takes another part's dimension or material shows."""
    from crosscheck.engines.reference_layout import derive
    from ujfe.fe.sections import Material
    from ujfe.joint.parameters import Materials

    steel, aluminium = Material(2.1e11, 7850.0, 0.3), Material(7.0e10, 2700.0, 0.33)
    p = replace(ujfe.read_case("case1"), input_shaft_diameter=0.024, output_shaft_diameter=0.018,
                input_shaft_bore=0.012, output_shaft_bore=0.006, yoke_width=0.010,
                yoke_height=0.020, materials=Materials(input_shaft=aluminium, output_yoke=aluminium,
                                                       cross_pin=steel))
    model = ujfe.Model(p)
    reference = derive(model.mesh, p).sections
    props = model.mesh.props
    for key in ("A", "Iy", "Iz", "E", "G", "rho"):
        assert np.allclose(getattr(props, key), reference[key], rtol=1e-9, atol=0.0), key


def test_floquet_monodromy_is_the_jacobian_of_the_exact_period_map():
    """The monodromy ujfe integrates along the steady orbit (variational equations with RK4,
    96 steps) against central differences of the exact flow over one period (scipy DOP853 on
    G² x″ + G G′ (1 + x′)² + x/r² + (2ζ/r) x′ = 0, REFERENCE.md §6): a variational coefficient
    that is not the derivative of the equation of motion shows (dropping the G′² of the
    product rule: 4.9e-2; correct: 9.7e-8, RK4's error)."""
    from scipy.integrate import solve_ivp

    from ujfe.drive.chain import JointChain
    from ujfe.drive.floquet import steady_state

    chain = JointChain((np.radians(25.0), np.radians(15.0)), (0.0, np.radians(30.0)))
    r, zeta, h = 0.8, 0.05, 1e-5
    orbit = steady_state(chain, r, zeta, tol=1e-13)
    x0, v0 = float(orbit.x0[()]), float(orbit.v0[()])

    def rhs(tau, y):
        G, G1, _ = chain.ratio(tau + y[0])
        return [y[1], -(G * G1 * (1 + y[1]) ** 2 + y[0] / r**2 + 2 * zeta / r * y[1]) / G**2]

    def period(x, v):
        return solve_ivp(rhs, (0.0, np.pi), [x, v], method="DOP853", rtol=1e-13, atol=1e-15).y[:, -1]

    assert np.allclose(period(x0, v0), [x0, v0], atol=1e-7)          # the orbit is periodic
    jacobian = np.column_stack([(period(x0 + h, v0) - period(x0 - h, v0)) / (2 * h),
                                (period(x0, v0 + h) - period(x0, v0 - h)) / (2 * h)])
    monodromy = np.asarray(orbit.monodromy).reshape(2, 2)
    assert np.abs(monodromy - jacobian).max() < 1e-5 * np.abs(jacobian).max()
