"""The bad-input promise (README): bad input of any kind gets one line naming the field or
path and what is allowed, exit code 2 (``InputError`` in Python), no traceback, and nothing
created, changed or deleted. A corpus over case files, CLI options, API calls and output
paths, a property over the whole parameter space, and the interrupt and kill contracts.
"""
import hashlib
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ujfe
from crosscheck.__main__ import main as crosscheck_main
from crosscheck.core import registry
from crosscheck.core.group import GroupResult
from crosscheck.core.records import gate
from crosscheck.core.runner import duplicate_id_rows
from ujfe.analysis.sweep import frequency_sweep
from ujfe.cli import main as ujfe_main
from ujfe.errors import InputError
from ujfe.joint.cases import MAX_CASE_BYTES
from ujfe.joint.parameters import GEOMETRY_FIELDS, RANGES, JointParameters

ROOT = Path(__file__).resolve().parent.parent


def tree(folder: Path) -> dict:
    """Every path under ``folder`` with its kind and content digest: what 'nothing changed'
    compares."""
    state = {}
    for path in sorted(folder.rglob("*")):
        if path.is_symlink():
            state[str(path)] = ("link", os.readlink(path))
        elif path.is_fifo():
            state[str(path)] = ("fifo",)
        elif path.is_dir():
            state[str(path)] = ("dir",)
        else:
            state[str(path)] = ("file", hashlib.sha256(path.read_bytes()).hexdigest())
    return state


def assert_one_line(err: str, field: str) -> None:
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert err.startswith(f"{field}:"), err
    assert "Traceback" not in err and ".tmp" not in err and ".ujfe-probe" not in err


def refused(run, argv, field, folder: Path, capsys) -> None:
    """``run(argv)`` exits 2 with one line naming ``field`` and leaves ``folder`` as it was."""
    before = tree(folder)
    code = run(argv)
    out, err = capsys.readouterr()
    assert (code, out) == (2, ""), err
    assert_one_line(err, field)
    assert tree(folder) == before


# --- case files -------------------------------------------------------------------------

def toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, float) and math.isnan(value):
        return "nan"
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    if isinstance(value, list):
        return "[" + ", ".join(map(toml_value, value)) + "]"
    return repr(value)


BAD_NUMBERS = [0.0, -1.0, math.nan, math.inf, "wide", True, [1.0]]
FILE_CASES = []
for _name in GEOMETRY_FIELDS:
    low, high = RANGES[_name]
    for _value in BAD_NUMBERS + [low / 2, high * 2, 1e300, 1e-300]:
        FILE_CASES.append((f"[geometry]\n{_name} = {toml_value(_value)}\n", f"geometry.{_name}"))
for _bore in ("input_shaft_bore", "output_shaft_bore"):
    for _value in (-0.001, 0.01, 0.02, "x", math.nan):
        FILE_CASES.append((f"[geometry]\n{_bore} = {toml_value(_value)}\n", f"geometry.{_bore}"))
for _where, _head in (("material", "[material]"), ("material.cross_pin", "[material.cross_pin]"),
                      ("material.output_shaft", "[material.output_shaft]")):
    for _key, _values in (("E", [0.0, -2e11, 1e-300, 1e300, 1e5, 1e14, math.nan, "steel"]),
                          ("density", [0.0, -1.0, 1e-3, 1e6, math.inf, "x"]),
                          ("poisson", [-0.1, 0.5, 0.7, math.nan, "x"])):
        for _value in _values:
            FILE_CASES.append((f"{_head}\n{_key} = {toml_value(_value)}\n", f"{_where}.{_key}"))
for _key in ("input_shaft", "output_shaft", "yoke_branch", "cross_pin"):
    for _value in (0, -3, 2.5, "five", True, 100_001):
        FILE_CASES.append((f"[mesh]\n{_key} = {toml_value(_value)}\n", f"mesh.{_key}"))
FILE_CASES += [
    ("[mesh]\ncross_pin = 3\n", "mesh.cross_pin"),
    ("[mesh]\ninput_shaft = 100000\noutput_shaft = 100000\n", "mesh"),
    ('[supports]\ninput_end = "welded"\n', "supports.input_end"),
    ('[supports]\noutput_end = 3\n', "supports.output_end"),
    ("[supports]\nbearing_stiffness = [1, 2, 3]\n", "supports.bearing_stiffness"),
    ("[supports]\nbearing_stiffness = [-1, 0, 0, 0, 0, 0]\n", "supports.bearing_stiffness"),
    ("[supports]\nbearing_stiffness = [1e300, 0, 0, 0, 0, 0]\n", "supports.bearing_stiffness"),
    ("[supports]\nbearing_stiffness = [nan, 0, 0, 0, 0, 0]\n", "supports.bearing_stiffness"),
    ('[supports]\nbearing_stiffness = "stiff"\n', "supports.bearing_stiffness"),
    ('[supports]\noutput_end = "elastic"\n', "supports.bearing_stiffness"),
    ("[joint]\nalpha_deg = -1\n", "joint.alpha_deg"),
    ("[joint]\nalpha_deg = 90\n", "joint.alpha_deg"),
    ("[joint]\nalpha_deg = 1e300\n", "joint.alpha_deg"),
    ("[joint]\nalpha_deg = nan\n", "joint.alpha_deg"),
    ('[joint]\nalpha_deg = "steep"\n', "joint.alpha_deg"),
    ("[joint]\npsi_deg = 1e300\n", "joint.psi_deg"),
    ("[joint]\npsi_deg = -inf\n", "joint.psi_deg"),
    ("[joint]\npsi_deg = nan\n", "joint.psi_deg"),
    ("[geometry]\ncross_pin_length = 0.005\n", "geometry.cross_pin_length"),
    ("[geometry]\nyoke_offset = 0.002\n", "geometry.yoke_offset"),
    ("colour = 1\n", "colour"),
    ("[geometry]\nlength = 1\n", "geometry.length"),
    ("[material.crosspin]\nE = 1e11\n", "material.crosspin"),
    ("name = 3\n", "name"),
    ("geometry = 3\n", "geometry"),
    ("[geometry\n", "case"),
    ("a = = 1\n", "case"),
]


@pytest.mark.parametrize("text, field", FILE_CASES, ids=[f"file{i}" for i in range(len(FILE_CASES))])
def test_a_bad_case_file_is_one_line_and_writes_nothing(tmp_path, capsys, text, field):
    case = tmp_path / "joint.toml"
    case.write_text(text)
    refused(ujfe_main, ["modal", str(case), "--out", str(tmp_path / "out.json")], field,
            tmp_path, capsys)


def special_case_files(tmp_path: Path) -> list[tuple[str, str]]:
    big = tmp_path / "big.toml"
    big.write_bytes(b"# " + b"x" * MAX_CASE_BYTES + b"\n")
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00name = 1")
    folder = tmp_path / "folder.toml"
    folder.mkdir()
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    return [(str(big), "case"), (str(binary), "case"), (str(folder), "case"), (str(fifo), "case"),
            ("/dev/zero", "case"), ("/dev/null", "case"), (str(tmp_path / "missing.toml"), "case"),
            ("case9", "case"), ("", "case")]


def test_devices_pipes_folders_and_huge_files_are_refused_unread(tmp_path, capsys):
    for path, field in special_case_files(tmp_path):
        refused(ujfe_main, ["modal", path], field, tmp_path, capsys)


# --- CLI options --------------------------------------------------------------------------

FRF = ["frf", "case1", "--node", "1", "--dof", "x"]
CLI_CASES = [
    (["modal", "case1", "--modes", "0"], "modes"),
    (["modal", "case1", "--modes", "10000"], "modes"),
    (["modal", "case1", "--modes", "-3"], "modes"),
    (["modal", "case1", "--alpha", "95"], "joint.alpha_deg"),
    (["modal", "case1", "--alpha", "nan"], "joint.alpha_deg"),
    (["modal", "case1", "--psi", "1e300"], "joint.psi_deg"),
    (["modal", "case1", "--psi", "inf"], "joint.psi_deg"),
    (["sweep", "case1", "--modes", "100000"], "modes"),
    (["sweep", "case1", "--modes", "0"], "modes"),
    (["sweep", "case1", "--psi", "0:180"], "psi"),
    (["sweep", "case1", "--psi", "0:180:0"], "psi"),
    (["sweep", "case1", "--psi", "0:1e300:1e-300"], "psi"),
    (["sweep", "case1", "--alpha", "-5"], "joint.alpha_deg"),
    (FRF + ["--fmax", "1e300"], "fmax"),
    (FRF + ["--fmax", "nan"], "fmax"),
    (FRF + ["--fmin", "1e300"], "fmin"),
    (FRF + ["--damping", "1e300"], "damping"),
    (FRF + ["--damping", "-0.5"], "damping"),
    (FRF + ["--damping", "inf"], "damping"),
    (FRF + ["--points", "0"], "points"),
    (FRF + ["--points", "1000000000"], "points"),
    (FRF + ["--node", "999"], "node"),
    (["frf", "case1", "--node", "1", "--dof", "q"], "dof"),
    (["frf", "case1", "--node", "1", "--dof", "x", "--format", "png"], "out"),
    (["dynstiff", "case1", "--freq", "1e300", "--out", "OUT/d"], "freq"),
    (["dynstiff", "case1", "--freq", "10", "-1", "--out", "OUT/d"], "freq"),
    (["dynstiff", "case1", "--freq", "10", "--rayleigh", "1e300", "0", "--out", "OUT/d"], "rayleigh"),
    (["dynstiff", "case1", "--freq", "10", "--rayleigh", "0", "1e300", "--out", "OUT/d"], "rayleigh"),
    (["superelement", "case1", "--modes", "10000", "--out", "OUT/s"], "modes"),
    (["superelement", "case1", "--modes", "-1", "--out", "OUT/s"], "modes"),
    # output paths: '' is the working folder, never to be replaced
    (["modal", "case1", "--out", ""], "out"),
    (["cases", "--out", ""], "out"),
    (FRF + ["--out", ""], "out"),
    (["sweep", "case1", "--out", ""], "out"),
    (["export", "case1", "--format", "json", "--out", ""], "out"),
    (["superelement", "case1", "--modes", "2", "--out", ""], "out"),
    (["dynstiff", "case1", "--freq", "10", "--out", ""], "out"),
    (["modal", "case1", "--out", "OUT"], "out"),                   # a folder
    (["modal", "case1", "--out", "OUT/link.json"], "out"),         # a symlink
    (["modal", "case1", "--out", "OUT/pipe"], "out"),              # a FIFO
    (["modal", "case1", "--out", "OUT/file.txt/x.json"], "out"),   # under a file
    (FRF + ["--out", "OUT/link.json"], "out"),
    (["sweep", "case1", "--out", "OUT/file.txt"], "out"),
    (["export", "case1", "--format", "mtx", "--out", "OUT/file.txt"], "out"),
    (["dynstiff", "case1", "--freq", "10", "--out", "OUT/file.txt/d"], "out"),
]


@pytest.fixture
def outputs(tmp_path):
    """A folder with a user's file, a symlink to it and a FIFO: none may be replaced."""
    (tmp_path / "file.txt").write_text("the user's own")
    (tmp_path / "link.json").symlink_to(tmp_path / "file.txt")
    os.mkfifo(tmp_path / "pipe")
    return tmp_path


@pytest.mark.parametrize("argv, field", CLI_CASES, ids=[f"cli{i}" for i in range(len(CLI_CASES))])
def test_a_bad_option_is_one_line_and_writes_nothing(outputs, capsys, argv, field, monkeypatch):
    monkeypatch.chdir(outputs)
    argv = [a.replace("OUT", str(outputs)) for a in argv]
    refused(ujfe_main, argv, field, outputs, capsys)


# --- the Python API -----------------------------------------------------------------------

def clamped():
    return ujfe.load_case("case1", output_end="clamped")


API_CASES = [
    (lambda: ujfe.load_case(123), "case"),
    (lambda: ujfe.load_case(None), "case"),
    (lambda: ujfe.load_case(b"case1"), "case"),
    (lambda: ujfe.load_case(""), "case"),
    (lambda: ujfe.load_case("case1", refine=True), "refine"),
    (lambda: ujfe.load_case("case1", refine=0), "refine"),
    (lambda: ujfe.load_case("case1", refine=2.0), "refine"),
    (lambda: ujfe.load_case("case1", refine=10**9), "refine"),
    (lambda: ujfe.load_case("case1", refine=10**4), "mesh"),
    (lambda: ujfe.load_case("case1", colour=1), "colour"),
    (lambda: ujfe.load_case("case1", beam="rubber"), "beam"),
    (lambda: ujfe.load_case("case1", yoke_width=1e6), "geometry.yoke_width"),
    (lambda: ujfe.load_case("case1", input_shaft_length=1e-300), "geometry.input_shaft_length"),
    (lambda: ujfe.load_case("case1", cross_pin_diameter=1e-200), "geometry.cross_pin_diameter"),
    (lambda: ujfe.load_case("case1", materials="steel"), "material"),
    (lambda: ujfe.load_case("case1", bearing_stiffness=None), "supports.bearing_stiffness"),
    (lambda: ujfe.load_case("case1").modal(0), "modes"),
    (lambda: ujfe.load_case("case1").modal(10**6), "modes"),
    (lambda: ujfe.load_case("case1").modal(2.5), "modes"),
    (lambda: ujfe.load_case("case1").modal(True), "modes"),
    (lambda: ujfe.load_case("case1").modal(5, method="qr"), "method"),
    (lambda: ujfe.load_case("case1").modal(219, method="sparse"), "method"),
    (lambda: ujfe.load_case("case1", refine=400).modal(), "modes"),
    (lambda: clamped().static([1, 2, 3]), "loads"),
    (lambda: clamped().static({5: [1.0, 2.0]}), "loads[5]"),
    (lambda: clamped().static({5: "push"}), "loads[5]"),
    (lambda: clamped().static({5: [math.nan] * 6}), "loads[5]"),
    (lambda: clamped().static({5: [math.inf] + [0.0] * 5}), "loads[5]"),
    (lambda: clamped().static({999: [0.0] * 6}), "node"),
    (lambda: clamped().static({"5": [0.0] * 6}), "node"),
    (lambda: ujfe.load_case("case1").static({5: [0.0] * 6}), "supports"),
    (lambda: ujfe.load_case("case1").expand(np.zeros(3)), "q"),
    (lambda: ujfe.load_case("case1").expand(np.full(220, math.nan)), "q"),
    (lambda: ujfe.load_case("case1").expand("q"), "q"),
    (lambda: clamped().flexibility(-1), "node"),
    (lambda: frequency_sweep("case1", [0.0], n_modes=10**5), "modes"),
    (lambda: frequency_sweep("case1", [1e300]), "joint.psi_deg"),
    (lambda: frequency_sweep("case1", [], n_modes=2), "psi"),
]


@pytest.mark.parametrize("call, field", API_CASES, ids=[f"api{i}" for i in range(len(API_CASES))])
def test_a_bad_api_call_is_one_input_error_line(call, field):
    with pytest.raises(InputError) as caught:
        call()
    assert_one_line(f"{caught.value}\n", field)


# --- crosscheck's own options -------------------------------------------------------------

@pytest.fixture
def harness(tmp_path):
    """A report folder from an earlier run, a baseline, a user's file and odd paths."""
    (tmp_path / "base").mkdir()
    (tmp_path / "base" / "native.json").write_text('{"quantities": {}}')
    (tmp_path / "empty").mkdir()
    (tmp_path / "file.txt").write_text("the user's own")
    (tmp_path / "mixed").mkdir()
    (tmp_path / "mixed" / "summary.json").write_text('{"files": ["summary.json"]}')
    (tmp_path / "mixed" / "notes.txt").write_text("the user's own")
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "thesis.tex").write_text("the user's own")
    return tmp_path


HARNESS_CASES = [
    (["analytical", "--out", ""], "out"),
    (["analytical", "--out", "T/file.txt"], "out"),
    (["analytical", "--out", "T/mixed"], "out"),
    (["analytical", "--out", "T/other"], "out"),
    (["analytical", "--out", "T/file.txt/sub"], "out"),
    (["analytical", "--baseline", "T/missing"], "baseline"),
    (["analytical", "--baseline", "T/file.txt"], "baseline"),
    (["analytical", "--baseline", "T/empty"], "baseline"),
    (["analytical", "--baseline", ""], "baseline"),
    (["analytical", "--baseline", "T/file.txt", "--update-baseline"], "baseline"),
    (["analytical", "--update-baseline", "--quick"], "update-baseline"),
    (["kinematics", "--alpha", "95"], "alpha"),
    (["kinematics", "--alpha", "nan"], "alpha"),
    (["modal", "--case", "case7"], "case"),
    (["analytical", "--alpha", "20"], "alpha"),
    (["analytical", "--case", "case1"], "case"),
]


@pytest.mark.parametrize("argv, field", HARNESS_CASES,
                         ids=[f"harness{i}" for i in range(len(HARNESS_CASES))])
def test_a_bad_harness_option_is_one_line_and_writes_nothing(harness, capsys, argv, field):
    argv = [a.replace("T/", f"{harness}/") for a in argv]
    if "--out" not in argv:
        argv += ["--out", str(harness / "new")]
    if "--baseline" not in argv:
        argv += ["--baseline", str(harness / "base")]
    refused(crosscheck_main, argv, field, harness, capsys)


def test_the_corpus_is_large_and_distinct():
    cases = ([t for t, _ in FILE_CASES] + [tuple(a) for a, _ in CLI_CASES]
             + [tuple(a) for a, _ in HARNESS_CASES])
    assert len(set(cases)) == len(cases)
    assert len(cases) + len(API_CASES) + 9 >= 150     # 9: the special case files


# --- the whole parameter space ------------------------------------------------------------

def around(canonical, decades=2.0):
    """Nine in ten draws within ``decades`` (log-uniform) of the canonical value, one within
    eight: across the documented ranges and beyond, while the dependent rules (a cross pin
    longer than the shafts are thick) still hold often enough to reach the assembled model."""
    def scaled(d):
        return st.floats(-d, d).map(lambda e: canonical * 10.0 ** e)
    return st.one_of(*[scaled(decades)] * 9, scaled(8.0))


CANONICAL = JointParameters()
FIELDS = {name: around(getattr(CANONICAL, name)) for name in RANGES}


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(geometry=st.fixed_dictionaries(FIELDS), E=around(2e11, 4.0),
       density=around(7850.0, 3.0), poisson=st.floats(-0.05, 0.55),
       spring=around(1e8, 6.0), end=st.sampled_from(["free", "clamped", "elastic"]),
       alpha=st.floats(-1.0, 91.0))
def test_any_parameters_give_a_sound_model_or_one_line(geometry, E, density, poisson, spring,
                                                       end, alpha):
    from ujfe.fe.sections import Material
    material = Material(E, density, poisson)
    try:
        params = JointParameters(
            **geometry, materials={c: material for c in ("input_shaft", "input_yoke",
                                                         "cross_pin", "output_yoke",
                                                         "output_shaft")},
            input_shaft_elements=2, output_shaft_elements=2, yoke_branch_elements=1,
            cross_pin_elements=2, output_end=end, bearing_stiffness=(spring,) * 6,
            alpha_deg=alpha)
        result = ujfe.Model(params).modal()
    except InputError as error:
        assert_one_line(f"{error}\n", str(error).split(":")[0])
        return
    elastic = result.elastic_frequencies_hz
    assert np.all(np.isfinite(elastic)) and np.all(elastic > 0)


# --- files the harness and the CLI write ----------------------------------------------------

def test_a_report_folder_never_loses_a_users_file(tmp_path, capsys):
    out, base = tmp_path / "out", tmp_path / "base"
    assert crosscheck_main(["analytical", "--out", str(out), "--baseline", str(base),
                            "--update-baseline"]) == 0
    listed = json.loads((out / "summary.json").read_text())["files"]
    assert sorted(p.name for p in out.iterdir()) == listed
    (out / "notes.txt").write_text("mine")
    capsys.readouterr()
    assert crosscheck_main(["analytical", "--out", str(out), "--baseline", str(base)]) == 2
    assert capsys.readouterr().err == (
        f"out: a folder holding only an earlier report, got {str(out)!r}, which also holds "
        f"'notes.txt' (not written by a report: move it or choose another folder)\n")
    assert (out / "notes.txt").read_text() == "mine"


def test_a_rerun_replaces_only_what_the_earlier_report_wrote(tmp_path, capsys):
    out, base = tmp_path / "out", tmp_path / "base"
    assert crosscheck_main(["analytical", "--out", str(out), "--baseline", str(base),
                            "--update-baseline"]) == 0
    manifest = json.loads((out / "summary.json").read_text())
    (out / "stale_table.csv").write_text("from an earlier version")
    manifest["files"].append("stale_table.csv")
    (out / "summary.json").write_text(json.dumps(manifest))
    assert crosscheck_main(["analytical", "--out", str(out), "--baseline", str(base)]) == 0
    assert not (out / "stale_table.csv").exists()
    assert sorted(p.name for p in out.iterdir()) == json.loads(
        (out / "summary.json").read_text())["files"]


def test_a_killed_runs_temporary_folder_is_removed_by_the_next_run(tmp_path, capsys):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    leftover = tmp_path / f".out.tmp-{dead}"
    leftover.mkdir()
    (leftover / "summary.md").write_text("half")
    out, base = tmp_path / "out", tmp_path / "base"
    assert crosscheck_main(["analytical", "--out", str(out), "--baseline", str(base),
                            "--update-baseline"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["base", "out"]


def test_the_verdict_is_printed_when_stderr_is_not_a_terminal(tmp_path, capsys):
    out, base = tmp_path / "out", tmp_path / "base"
    assert crosscheck_main(["analytical", "--out", str(out), "--baseline", str(base),
                            "--update-baseline"]) == 0
    assert capsys.readouterr().err.splitlines()[-1] == f"PASS: report in {out / 'summary.md'}"


def markdown_rows(text: str) -> list[list[str]]:
    """The cells of every table row of rendered Markdown: split at unescaped ``|``."""
    rows = []
    for line in text.splitlines():
        if line.startswith("|"):
            cells, cell, escaped = [], "", False
            for ch in line[1:]:
                if escaped:
                    cell, escaped = cell + ch, False
                elif ch == "\\":
                    escaped = True
                elif ch == "|":
                    cells, cell = cells + [cell.strip()], ""
                else:
                    cell += ch
            rows.append(cells)
    return rows


def test_summary_tables_keep_their_cells_with_pipes_in_them(tmp_path, monkeypatch, capsys):
    def piped(options):
        result = GroupResult()
        result.checks.append(gate("pipes.one", "pipes", "a|b", "r", 1.0, 1.0, 0.5,
                                  detail="x | y \\ z"))
        return result
    monkeypatch.setitem(registry.groups(), "pipes", registry.Group("pipes", "pipes", piped))
    out, base = tmp_path / "out", tmp_path / "base"
    assert crosscheck_main(["pipes", "--out", str(out), "--baseline", str(base),
                            "--update-baseline"]) == 0
    rows = markdown_rows((out / "summary.md").read_text())
    header = ["id", "quantity", "unit", "value", "expected", "error", "error_kind", "tolerance",
              "status", "detail"]
    expected = ["pipes.one", "a|b", "-", "1", "1", "0", "rel", "0.5", "pass", "x | y \\ z"]
    assert rows[rows.index(header) + 2] == expected       # the front page's closest call
    page = markdown_rows((out / "group_pipes.md").read_text())
    assert page[page.index(header) + 2] == expected


def test_repeated_option_values_run_once_and_ids_stay_unique(tmp_path, monkeypatch, capsys):
    seen = []

    def echo(options):
        seen.append(options.get("level"))
        result = GroupResult()
        for level in options.get("level"):
            result.checks.append(gate(f"echo.{level}", "echo", "q", "r", 1.0, 1.0, 0.5))
        return result
    option = registry.Option("level", "level", "levels", "N", str)
    monkeypatch.setitem(registry.groups(), "echo",
                        registry.Group("echo", "echo", echo, options=(option,)))
    (tmp_path / "base").mkdir()
    (tmp_path / "base" / "native.json").write_text('{"quantities": {}}')
    assert crosscheck_main(["echo", "--level", "3", "3", "4", "--out", str(tmp_path / "out"),
                            "--baseline", str(tmp_path / "base")]) == 0
    assert seen == [("3", "4")]
    rows = duplicate_id_rows("echo", [gate("echo.3", "echo", "q", "r", 1, 1, 0)] * 2)
    assert [(r.id, r.status, r.detail) for r in rows] == [
        ("echo.unique_ids", "error", "1 repeated gate ids (first: echo.3)")]


def test_cli_outputs_keep_symlinks_fifos_and_users_files(outputs, cli):
    before = tree(outputs)
    code, out, err = cli("modal", "case1", "--out", str(outputs / "link.json"))
    assert (code, out) == (2, "")
    assert err == (f"out: a regular file path (not a symlink, folder, FIFO or device), "
                   f"got {str(outputs / 'link.json')!r}\n")
    assert tree(outputs) == before


def test_dynstiff_removes_only_its_own_earlier_frequency_files(tmp_path, cli):
    out = tmp_path / "dyn"
    assert cli("dynstiff", "case1", "--freq", "10", "20", "30", "--out", str(out))[0] == 0
    (out / "dynstiff_0009.mtx").write_text("a user's file of the same pattern")
    assert cli("dynstiff", "case1", "--freq", "10", "--out", str(out))[0] == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "dynstiff.npz", "dynstiff_0000.mtx", "dynstiff_0009.mtx", "dynstiff_dofs.txt"]


# --- interrupts -----------------------------------------------------------------------------

def start_kinematics(out: Path) -> subprocess.Popen:
    """The run as a user starts it in a terminal: SIGINT at its default even when this test
    runs as a background job, whose SIGINT the shell ignores (and the run keeps ignoring)."""
    return subprocess.Popen(
        [sys.executable, "-m", "crosscheck", "kinematics", "--quick", "--verbose",
         "--out", str(out)], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True, env={**os.environ, "OPENBLAS_NUM_THREADS": "1"},
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


@pytest.fixture(scope="module")
def earlier_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("interrupt") / "report"
    run = start_kinematics(out)
    run.communicate()
    assert run.returncode == 0
    return out


@pytest.mark.parametrize("signum, delay", [
    (signal.SIGINT, None),         # during the imports, before the run
    (signal.SIGINT, 0.2),          # inside the first exudyn time integrations
    (signal.SIGTERM, 1.0),         # later in the group
])
def test_a_signal_stops_the_run_at_once_and_keeps_the_previous_report(earlier_report, signum,
                                                                      delay):
    before = tree(earlier_report.parent)
    run = start_kinematics(earlier_report)
    if delay is None:
        time.sleep(0.3)
    else:
        assert run.stderr.readline() == "[1/1] kinematics …\n"
        time.sleep(delay)
    sent = time.perf_counter()
    run.send_signal(signum)
    _, err = run.communicate(timeout=60)
    waited = time.perf_counter() - sent
    assert run.returncode == 128 + signum
    name = signal.Signals(signum).name
    assert err.splitlines()[-1] in (
        f"interrupted by {name}: no report written, {earlier_report} left as it was",
        f"interrupted by {name} before the run started: no report written")
    assert "Traceback" not in err
    assert waited < 10.0                 # one exudyn solve at most, not the whole group
    assert tree(earlier_report.parent) == before
