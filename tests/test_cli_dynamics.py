"""``python -m ujfe frf | superelement | dynstiff`` and the joint split they stand on
(``ujfe.analysis.substructure``): outputs, physics, and the exact one-line messages for bad input."""
import io
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
import scipy.io
from scipy.signal import find_peaks

import ujfe
from ujfe.analysis import condensation
from ujfe.analysis.frf import frf_figure
from ujfe.analysis.modal import eigen_solve
from ujfe.analysis.substructure import node_coordinates, split_joint
from ujfe.cli import main
from ujfe.errors import InputError

FRF = ["frf", "case1", "--node", "1", "--dof", "x,y,z"]
FRF_COLUMNS = ["frequency_hz", "abs_H_xx_m_per_N", "phase_H_xx_deg", "abs_H_yy_m_per_N",
               "phase_H_yy_deg", "abs_H_zz_m_per_N", "phase_H_zz_deg"]
LABELS = [f"{node}.{dof}" for node in ("input_shaft_end", "output_shaft_start")
          for dof in ("ux", "uy", "uz", "rx", "ry", "rz")]


@pytest.fixture(scope="module")
def case1():
    return ujfe.load_case("case1")


# --- ujfe.analysis.substructure ------------------------------------------------------------------------

@pytest.mark.parametrize("case, changes", [("case1", {}), ("seed2", {"alpha_deg": 20.0,
                                                                     "psi_deg": 30.0})])
def test_split_is_exact(case, changes):
    model = ujfe.load_case(case, **changes)
    split = split_joint(model)
    for part_sum, full in ((split.K_joint + split.K_shafts, model.K_reduced),
                           (split.M_joint + split.M_shafts, model.M_reduced)):
        assert abs(part_sum - full).max() <= 1e-14 * abs(full).max()


def test_interface_is_the_12_coordinates_of_the_two_shaft_ends(case1):
    split = split_joint(case1)
    named = case1.mesh.named
    assert len(split.interface) == len(set(split.interface)) == 12
    assert np.array_equal(split.interface, np.concatenate(
        [node_coordinates(case1, named["input_shaft_end"]),
         node_coordinates(case1, named["output_shaft_start"])]))
    assert np.array_equal(split.joint[:12], split.interface)
    assert np.array_equal(split.shafts[:12], split.interface)
    assert np.intersect1d(split.joint, split.shafts).tolist() == sorted(split.interface)
    assert sorted(np.union1d(split.joint, split.shafts)) == list(range(case1.free_dofs))
    assert list(split.labels) == LABELS
    M, K, C = split.joint_matrices((0.5, 1e-5))
    assert M.shape == K.shape == C.shape == (len(split.joint),) * 2
    assert abs(C - (0.5 * M + 1e-5 * K)).max() <= 1e-15 * abs(C).max()
    assert split.shaft_matrices()[2] is None


def test_node_coordinates_are_the_nodes_own_dof(case1):
    node = case1.mesh.named["driving_shaft_node2"]
    q = node_coordinates(case1, node)
    assert np.array_equal(case1.T[6 * node:6 * node + 6][:, q].toarray(), np.eye(6))


@pytest.mark.parametrize("which, message", [
    ("pin_end", "node: a node whose six DOF are free coordinates (not a pin end, not supported), "
                "got 17"),
    ("clamped", "node: a node whose six DOF are free coordinates (not a pin end, not supported), "
                "got 0"),
    ("absent", "node: a node id in [0, 40], got 41"),
])
def test_node_coordinates_rejects_nodes_without_own_coordinates(case1, which, message):
    node = {"pin_end": case1.mesh.pin_joints[0].pin_node, "clamped": 0, "absent": 41}[which]
    with pytest.raises(InputError) as error:
        node_coordinates(case1, node)
    assert str(error.value) == message


# --- frf ----------------------------------------------------------------------------------------

def test_frf_csv_on_stdout_has_the_columns_and_the_default_band(cli):
    code, out, err = cli(*FRF)
    assert (code, err) == (0, "")
    table = pd.read_csv(io.StringIO(out))
    assert list(table.columns) == FRF_COLUMNS and len(table) == 1000
    assert table["frequency_hz"].iloc[0] == 0.0 and table["frequency_hz"].iloc[-1] == 200.0
    # f = 0: the elastic static compliance, finite and real
    assert np.all(np.isfinite(table.iloc[0])) and table.iloc[0]["abs_H_yy_m_per_N"] > 0.0


def test_frf_peak_is_at_the_first_elastic_frequency(cli, case1):
    code, out, _ = cli(*FRF, "--fmin", "0.5", "--fmax", "10", "--points", "951")
    table = pd.read_csv(io.StringIO(out))
    first = case1.modal(case1.zero_mode_count + 1).elastic_frequencies_hz[0]
    for d in "yz":
        peak = table["frequency_hz"].iloc[find_peaks(table[f"abs_H_{d}{d}_m_per_N"])[0][0]]
        assert peak == pytest.approx(first, rel=1e-2)
    # a drive-point receptance lags: phase in [-180°, 0°]
    assert table["phase_H_yy_deg"].between(-180.0, 1e-9).all()


def test_frf_damping_changes_the_peak_height(cli):
    heights = []
    for zeta in ("0.01", "0.02"):
        out = cli(*FRF, "--fmin", "4", "--fmax", "4.3", "--points", "301",
                  "--damping", zeta)[1]
        heights.append(pd.read_csv(io.StringIO(out))["abs_H_yy_m_per_N"].max())
    assert heights[0] / heights[1] == pytest.approx(2.0, rel=0.05)


def test_frf_writes_csv_and_png_files(cli, tmp_path):
    csv = tmp_path / "frf.csv"
    assert cli(*FRF, "--points", "50", "--out", str(csv)) == (0, "", "")
    assert list(pd.read_csv(csv).columns) == FRF_COLUMNS
    png = tmp_path / "plots" / "frf.png"
    assert cli(*FRF, "--format", "png", "--out", str(png)) == (0, "", "")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    figure = frf_figure(pd.read_csv(csv), "case1")
    assert [ax.get_ylabel() for ax in figure.axes] == [f"|H_{d}{d}| [m/N]" for d in "xyz"]
    assert all(ax.get_yscale() == "log" for ax in figure.axes)


@pytest.mark.parametrize("failure", [OSError(28, "No space left on device"), KeyboardInterrupt()])
def test_a_file_set_is_written_whole_or_not_at_all(cli, tmp_path, monkeypatch, failure):
    """superelement writes five files: a failure at the fourth (disk full, or Ctrl-C) leaves
    the set of an earlier run exactly as it was and no temporary file, never a mix of the two."""
    out = tmp_path / "se"
    assert cli("superelement", "case1", "--modes", "3", "--out", str(out))[0] == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    calls = []
    real = scipy.io.mmwrite

    def failing(target, *args, **kwargs):
        calls.append(target)
        if len(calls) == 3:
            raise failure
        return real(target, *args, **kwargs)

    monkeypatch.setattr(scipy.io, "mmwrite", failing)
    code, _, err = cli("superelement", "case1", "--modes", "5", "--out", str(out))
    if isinstance(failure, OSError):
        assert (code, err) == (2, f"out: a writable path, got '{out / 'superelement_T.mtx'}' "
                                  "(No space left on device)\n")
    else:
        assert (code, err) == (130, "interrupted by SIGINT: stopped, no partial file left\n")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


# --- superelement ---------------------------------------------------------------------------------

def test_superelement_files_reproduce_the_full_models_frequencies(cli, tmp_path, case1):
    out = tmp_path / "se"
    code, stdout, err = cli("superelement", "case1", "--modes", "5", "--out", str(out))
    assert (code, err) == (0, "")
    data = np.load(out / "superelement.npz")
    lines = stdout.splitlines()
    assert lines[0] == ("case1: Craig-Bampton superelement of the joint, N = 5, 12 interface + "
                        "5 modal = 17 coordinates (joint 166, 154 interior), lowest "
                        f"fixed-interface frequency {data['fixed_interface_hz'][0]:.6g} Hz")
    names = ["superelement.npz", "superelement_M.mtx", "superelement_K.mtx",
             "superelement_T.mtx", "superelement_dofs.txt"]
    assert lines[1:] == [str(out / name) for name in names]
    assert sorted(p.name for p in out.iterdir()) == sorted(names)
    M, K = (scipy.io.mmread(out / f"superelement_{n}.mtx") for n in "MK")
    assert np.array_equal(M, data["M"]) and np.array_equal(K, data["K"])
    assert np.array_equal(scipy.io.mmread(out / "superelement_T.mtx"), data["T"])
    assert M.shape == K.shape == (17, 17) and data["T"].shape == (166, 17)
    assert np.allclose(M[12:, 12:], np.eye(5), atol=1e-12)
    dofs = (out / "superelement_dofs.txt").read_text().splitlines()
    assert dofs == list(data["dof_labels"]) == LABELS + [f"eta{k:03d}" for k in range(1, 6)]
    assert np.all(data["fixed_interface_hz"] > 5000.0)

    cb = condensation.CraigBampton(M, K, data["T"], data["boundary"], data["interior"],
                               data["fixed_interface_hz"])
    M_s, K_s, _ = split_joint(case1).shaft_matrices()
    Mc, Kc = condensation.couple_superelement(M_s, K_s, np.arange(12), cb)
    full = case1.modal()
    target = full.elastic_frequencies_hz[full.elastic_frequencies_hz < 200.0]
    omega2 = eigen_solve(Kc, Mc, case1.zero_mode_count + len(target))[0]
    f = np.sqrt(omega2[case1.zero_mode_count:]) / (2 * np.pi)
    assert len(target) == 10
    assert np.max(np.abs(f - target) / target) < 1e-5      # measured 1e-6; the gate is 1e-3


def test_superelement_with_no_modes_is_the_guyan_reduction(cli, tmp_path):
    code, stdout, _ = cli("superelement", "case1", "--modes", "0", "--out", str(tmp_path))
    assert code == 0 and stdout.splitlines()[0].endswith(
        "12 interface + 0 modal = 12 coordinates (joint 166, 154 interior), "
        "no fixed-interface modes (Guyan reduction)")
    assert np.load(tmp_path / "superelement.npz")["K"].shape == (12, 12)


# --- dynstiff -------------------------------------------------------------------------------------

@pytest.mark.parametrize("rayleigh", [None, (0.5, 1e-5)])
def test_dynstiff_is_the_joints_dynamic_stiffness(cli, tmp_path, case1, rayleigh):
    freqs = [0.0, 10.0, 55.5]
    extra = [] if rayleigh is None else ["--rayleigh", *map(str, rayleigh)]
    code, stdout, err = cli("dynstiff", "case1", "--freq", *map(str, freqs),
                            "--out", str(tmp_path), *extra)
    assert (code, err) == (0, "")
    names = ["dynstiff.npz", "dynstiff_0000.mtx", "dynstiff_0001.mtx", "dynstiff_0002.mtx",
             "dynstiff_dofs.txt"]
    assert stdout.splitlines() == [str(tmp_path / name) for name in names]
    data = np.load(tmp_path / "dynstiff.npz")
    D = data["D"]
    assert D.shape == (3, 12, 12) and D.dtype == np.complex128
    assert data["freqs_hz"].tolist() == freqs
    assert list(data["dof_labels"]) == LABELS
    assert (tmp_path / "dynstiff_dofs.txt").read_text().splitlines() == LABELS
    for k in range(3):
        assert np.array_equal(scipy.io.mmread(tmp_path / f"dynstiff_{k:04d}.mtx"), D[k])
        assert np.abs(D[k] - D[k].T).max() <= 1e-12 * np.abs(D[k]).max()
    M, K, C = split_joint(case1).joint_matrices(rayleigh)
    direct = condensation.dynamic_stiffness(M, K, C, np.arange(12), freqs)
    assert np.abs(D - direct).max() <= 1e-12 * np.abs(direct).max()
    if rayleigh is None:
        assert np.all(D.imag == 0.0)
        # D(0) is the Guyan stiffness, the interface block of the N = 0 superelement
        guyan = condensation.craig_bampton(M, K, np.arange(12), 0).K
        assert np.abs(D[0].real - guyan).max() <= 1e-9 * np.abs(guyan).max()
    else:
        assert np.abs(D[1:].imag).max() > 1e-6 * np.abs(D[1:]).max()


# --- bad input ------------------------------------------------------------------------------------

@pytest.mark.parametrize("argv, message", [
    (FRF + ["--node", "99"], "node: a node id in [0, 40], got 99"),
    (FRF + ["--node", "-1"], "node: a node id in [0, 40], got -1"),
    (FRF + ["--dof", "x,w"], "dof: a comma-separated list of distinct x, y, z, got 'x,w'"),
    (FRF + ["--dof", "x,x"], "dof: a comma-separated list of distinct x, y, z, got 'x,x'"),
    (FRF + ["--fmax", "0"], "fmax: a frequency in (fmin = 0, 1e+06] [Hz], got 0.0"),
    (FRF + ["--fmin", "50", "--fmax", "20"], "fmax: a frequency in (fmin = 50, 1e+06] [Hz], got 20.0"),
    (FRF + ["--fmax", "inf"], "fmax: a frequency in (fmin = 0, 1e+06] [Hz], got inf"),
    (FRF + ["--fmin", "-1"], "fmin: a finite number in [0, 1e+06) [Hz], got -1.0"),
    (FRF + ["--fmin", "nan"], "fmin: a finite number in [0, 1e+06) [Hz], got nan"),
    (FRF + ["--points", "1"], "points: an integer in [2, 100000], got 1"),
    (FRF + ["--damping", "-0.01"],
     "damping: a finite number in [0, 1] (modal damping ratio, 0.01 = 1 %), got -0.01"),
    (FRF + ["--damping", "nan"],
     "damping: a finite number in [0, 1] (modal damping ratio, 0.01 = 1 %), got nan"),
    (["frf", "case9", "--node", "1", "--dof", "x"],
     f"case: a TOML file or one of {', '.join(ujfe.builtin_cases())}, got 'case9'"),
    (["superelement", "case1", "--modes", "-1"], "modes: an integer in [0, 154], got -1"),
    (["superelement", "case1", "--modes", "155"], "modes: an integer in [0, 154], got 155"),
    (["dynstiff", "case1", "--freq", "10", "-1"], "freq: frequencies in [0, 1e+06] [Hz], got -1.0"),
    (["dynstiff", "case1", "--freq", "nan"], "freq: frequencies in [0, 1e+06] [Hz], got nan"),
    (["dynstiff", "case1", "--freq", "inf"], "freq: frequencies in [0, 1e+06] [Hz], got inf"),
    (["dynstiff", "case1", "--freq", "10", "--rayleigh", "-0.5", "1e-5"],
     "rayleigh: a in [0, 1e+06] [1/s] and b in [0, 1] [s], got -0.5 1e-05"),
    (["dynstiff", "case1", "--freq", "10", "--rayleigh", "0.5", "nan"],
     "rayleigh: a in [0, 1e+06] [1/s] and b in [0, 1] [s], got 0.5 nan"),
])
def test_bad_values_give_one_line_exit_2_and_write_nothing(cli, tmp_path, argv, message):
    out = tmp_path / ("frf.csv" if argv[0] == "frf" else "dir")
    assert cli(*argv, "--out", str(out)) == (2, "", message + "\n")
    assert list(tmp_path.iterdir()) == []


def test_png_needs_out_and_out_must_fit(cli, tmp_path):
    assert cli(*FRF, "--format", "png") == (
        2, "", "out: a file path for the plot, required with --format png, got none\n")
    assert cli(*FRF, "--out", str(tmp_path)) == (
        2, "", f"out: a regular file path (not a symlink, folder, FIFO or device), got {str(tmp_path)!r}\n")
    taken = tmp_path / "taken"
    taken.write_text("a file")
    for command, files in (("superelement", "superelement.npz and superelement_*.mtx"),
                           ("dynstiff", "dynstiff.npz and dynstiff_*.mtx")):
        extra = ["--modes", "2"] if command == "superelement" else ["--freq", "10"]
        assert cli(command, "case1", *extra, "--out", str(taken)) == (
            2, "", f"out: a directory for {files}, got {str(taken)!r}\n")
    assert taken.read_text() == "a file" and list(tmp_path.iterdir()) == [taken]


@pytest.mark.parametrize("argv, message", [
    (["frf", "case1", "--dof", "x"], "python -m ujfe frf: the following arguments are required: "
                                     "--node"),
    (["superelement", "case1", "--modes", "2"],
     "python -m ujfe superelement: the following arguments are required: --out"),
    (["dynstiff", "case1", "--out", "d"],
     "python -m ujfe dynstiff: the following arguments are required: --freq"),
    (["dynstiff", "case1", "--freq", "1", "--out", "d", "--rayleigh", "1"],
     "python -m ujfe dynstiff: argument --rayleigh: expected 2 arguments"),
])
def test_bad_arguments_give_one_line_and_exit_2(capsys, argv, message):
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2 and capsys.readouterr().err == message + "\n"


def test_no_traceback_from_the_real_command(tmp_path):
    done = subprocess.run([sys.executable, "-m", "ujfe", *FRF, "--node", "99", "--out",
                           str(tmp_path / "frf.csv")], capture_output=True, text=True)
    assert (done.returncode, done.stdout, done.stderr) == (
        2, "", "node: a node id in [0, 40], got 99\n")
    assert list(tmp_path.iterdir()) == []


def test_frf_node_by_name_is_the_node_by_id(cli, case1):
    by_name = cli("frf", "case1", "--node", "driving_shaft_node2", "--dof", "y", "--points", "5")
    node = case1.mesh.named["driving_shaft_node2"]
    assert by_name == cli("frf", "case1", "--node", str(node), "--dof", "y", "--points", "5")
    assert cli("frf", "case1", "--node", "hub", "--dof", "y") == (2, "", (
        "node: a 0-based node id in [0, 40] or a named node (cross_centre, driving_shaft_node2, "
        "input_clamp, input_shaft_end, output_end, output_shaft_start), got 'hub'\n"))
