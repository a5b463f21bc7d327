"""The crosscheck driver: report files, baseline regressions, errors, atomic writes."""
import json
import os
from pathlib import Path
from types import SimpleNamespace

import pytest

from crosscheck.__main__ import main
from crosscheck.core import baseline, registry
from crosscheck.core.group import GroupResult
from crosscheck.core.records import gate

SCHEMA_KEYS = {"id", "group", "quantity", "reference", "value", "expected", "error",
               "error_kind", "tolerance", "status", "detail"}


def tiny_group(value=1.0):
    """A real group module's contract with one native quantity, fast enough for tests."""
    class Module:
        @staticmethod
        def run(options):
            result = GroupResult()
            result.checks.append(gate("tiny.one", "tiny", "q", "r", value, 1.0, 0.5))
            result.native["tiny.one"] = value
            return result
    return Module


@pytest.fixture
def tiny(monkeypatch):
    modules = {"tests.tiny": tiny_group()}
    monkeypatch.setitem(registry.groups(), "tiny", registry.Group(
        "tiny", "a test group", lambda options: modules["tests.tiny"].run(options)))
    return modules


def test_report_files_and_schema(tmp_path, capsys):
    out, base = tmp_path / "out", tmp_path / "base"
    assert main(["analytical", "--out", str(out), "--baseline", str(base), "--update-baseline"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["passed"] is True
    assert set(summary["versions"]) >= {"python", "numpy", "scipy", "exudyn", "pin"}
    assert all(set(c) == SCHEMA_KEYS for c in summary["checks"])
    assert {c["status"] for c in summary["checks"]} == {"pass"}
    front = (out / "summary.md").read_text()
    assert front.startswith("# Crosscheck: PASS")
    assert "[analytical](group_analytical.md)" in front and "## Closest call of each group" in front
    page = (out / "group_analytical.md").read_text()
    assert page.startswith("# analytical: ") and "| unit " in page
    assert len(front.splitlines()) < 40
    assert (out / "checks_analytical.csv").exists() and (out / "analytical_beams.csv").exists()
    assert json.loads((base / "native.json").read_text())["quantities"]


def test_a_moved_native_quantity_fails_with_old_and_new(tmp_path, tiny):
    out, base = tmp_path / "out", tmp_path / "base"
    assert main(["tiny", "--out", str(out), "--baseline", str(base), "--update-baseline"]) == 0
    tiny["tests.tiny"] = tiny_group(1.0 + 1e-6)
    assert main(["tiny", "--out", str(out), "--baseline", str(base)]) == 1
    moved = [c for c in json.loads((out / "summary.json").read_text())["checks"]
             if c["id"] == "baseline.tiny.one"][0]
    assert (moved["status"], moved["value"], moved["expected"]) == ("fail", 1.0 + 1e-6, 1.0)
    assert "tiny.one" in (out / "regressions.csv").read_text()
    assert main(["tiny", "--out", str(out), "--baseline", str(base), "--update-baseline"]) == 0


def test_a_group_that_cannot_run_is_an_error_not_a_pass(tmp_path, monkeypatch):
    def broken(options):
        raise ModuleNotFoundError("No module named 'pinocchio'")
    monkeypatch.setitem(registry.groups(), "broken",
                        registry.Group("broken", "a broken group", broken))
    out = tmp_path / "out"
    assert main(["broken", "--out", str(out), "--baseline", str(tmp_path / "none"),
                 "--update-baseline"]) == 1
    checks = json.loads((out / "summary.json").read_text())["checks"]
    row = [c for c in checks if c["group"] == "broken"][0]
    assert row["status"] == "error" and "No module named 'pinocchio'" in row["detail"]
    assert [c["status"] for c in checks if c["id"] == "baseline.file"] == ["error"]


def test_an_interrupted_write_leaves_the_previous_report(tmp_path, tiny):
    out, base = tmp_path / "out", tmp_path / "base"
    assert main(["tiny", "--out", str(out), "--baseline", str(base), "--update-baseline"]) == 0
    before = (out / "summary.json").read_text()

    class Interrupting:
        def savefig(self, *args, **kwargs):
            raise KeyboardInterrupt

    class WithFigure:
        @staticmethod
        def run(options):
            result = tiny_group().run(options)
            result.figures["plot"] = Interrupting()
            return result
    tiny["tests.tiny"] = WithFigure
    with pytest.raises(KeyboardInterrupt):
        main(["tiny", "--out", str(out), "--baseline", str(base)])
    assert (out / "summary.json").read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["base", "out"]


def test_bad_options_are_one_line_exit_2_and_write_nothing(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["kinematics", "--alpha", "95", "--out", str(out)]) == 2
    assert capsys.readouterr().err == "alpha: must lie in [0, 90) degrees, got 95\n"
    assert main(["modal", "--case", "case7", "--out", str(out)]) == 2
    assert capsys.readouterr().err.startswith("case: one of case1, case2")
    assert main(["analytical", "--alpha", "20", "--out", str(out)]) == 2
    assert capsys.readouterr().err == "alpha: an option of the kinematics group, not of analytical\n"
    assert not out.exists()


def test_list_names_every_group_and_its_checks(capsys):
    assert main(["list"]) == 0
    text = capsys.readouterr().out
    assert set(registry.groups()) >= {"analytical", "kinematics", "modal", "frf", "study"}
    for group in registry.groups().values():
        assert f"{group.name}: {group.description}" in text
        assert group.checks, f"{group.name} declares no checks"
        for pattern, _ in group.checks:
            assert pattern in text


def test_a_new_group_is_one_module(tmp_path, monkeypatch):
    """A module in crosscheck/groups declaring GROUP is found, listed, runnable and gets its
    options on the command line, with no other file edited."""
    import sys

    import crosscheck.groups
    folder = tmp_path / "groups"
    folder.mkdir()
    (folder / "extra.py").write_text(
        "from crosscheck.core.group import GroupResult\n"
        "from crosscheck.core.records import gate\n"
        "from crosscheck.core.registry import Group, Option\n"
        "def run(options):\n"
        "    result = GroupResult()\n"
        "    value = float(options.get('level')[0]) if options.get('level') else 1.0\n"
        "    result.checks.append(gate('extra.one', 'extra', 'q', 'r', value, 1.0, 0.5))\n"
        "    return result\n"
        "GROUP = Group('extra', 'a group from one new module', run, (('extra.one', 'q'),),\n"
        "              (Option('level', 'level', 'a level', 'X', float),))\n")
    monkeypatch.setattr(crosscheck.groups, "__path__", [*crosscheck.groups.__path__, str(folder)])
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "crosscheck.groups.extra", raising=False)
    registry.groups.cache_clear()
    try:
        assert "extra" in registry.groups()
        out = tmp_path / "out"
        (tmp_path / "native.json").write_text('{"quantities": {}}')
        assert main(["extra", "--level", "3", "--out", str(out), "--baseline", str(tmp_path)]) == 1
        checks = json.loads((out / "summary.json").read_text())["checks"]
        assert [c["status"] for c in checks if c["id"] == "extra.one"] == ["fail"]
        assert main(["analytical", "--level", "3", "--out", str(out)]) == 2
    finally:
        registry.groups.cache_clear()


def test_check_ids_are_unique_in_a_run(tmp_path):
    out = tmp_path / "out"
    main(["analytical", "--out", str(out), "--baseline", str(tmp_path / "base"), "--update-baseline"])
    ids = [c["id"] for c in json.loads((out / "summary.json").read_text())["checks"]]
    assert len(ids) == len(set(ids))


def test_a_vanished_quantity_fails_only_in_a_complete_run(tmp_path, tiny):
    out, base = tmp_path / "out", tmp_path / "base"
    assert main(["tiny", "--out", str(out), "--baseline", str(base), "--update-baseline"]) == 0

    class WithoutNative:
        @staticmethod
        def run(options):
            result = tiny_group().run(options)
            result.native.clear()
            return result
    tiny["tests.tiny"] = WithoutNative
    assert main(["tiny", "--quick", "--out", str(out), "--baseline", str(base)]) == 0
    assert main(["tiny", "--out", str(out), "--baseline", str(base)]) == 1
    row = [c for c in json.loads((out / "summary.json").read_text())["checks"]
           if c["id"] == "baseline.tiny"][0]
    assert (row["status"], row["value"]) == ("fail", 1.0) and "1 missing" in row["detail"]
    assert "missing" in (out / "regressions.csv").read_text()


def test_a_quantity_not_in_the_baseline_fails_a_complete_run(tmp_path, tiny):
    out, base = tmp_path / "out", tmp_path / "base"
    base.mkdir()
    (base / "native.json").write_text('{"quantities": {}}')
    assert main(["tiny", "--out", str(out), "--baseline", str(base)]) == 1
    assert main(["tiny", "--quick", "--out", str(out), "--baseline", str(base)]) == 0


def test_update_baseline_refuses_partial_runs_and_lists_what_it_accepts(tmp_path, tiny, capsys):
    out, base = tmp_path / "out", tmp_path / "base"
    assert main(["tiny", "--quick", "--update-baseline", "--out", str(out),
                 "--baseline", str(base)]) == 2
    flags = ["--quick", *(f"--{flag}" for flag in registry.options())]
    assert flags[:3] == ["--quick", "--alpha", "--case"]           # every group's options
    assert capsys.readouterr().err == (f"update-baseline: only with the default options (no "
                                       f"{', '.join(flags[:-1])} or {flags[-1]}), so that "
                                       f"every quantity is recomputed\n")
    assert not base.exists() and not out.exists()
    assert main(["tiny", "--update-baseline", "--out", str(out), "--baseline", str(base)]) == 0
    tiny["tests.tiny"] = tiny_group(1.0 + 1e-6)
    assert main(["tiny", "--update-baseline", "--out", str(out), "--baseline", str(base)]) == 0
    assert "accepted" in (out / "regressions.csv").read_text()
    assert json.loads((base / "native.json").read_text())["quantities"]["tiny.one"] == 1.0 + 1e-6


def test_an_interrupted_baseline_update_leaves_the_old_baseline_and_no_temporary(
        tmp_path, tiny, monkeypatch):
    out, base = tmp_path / "out", tmp_path / "base"
    assert main(["tiny", "--update-baseline", "--out", str(out), "--baseline", str(base)]) == 0
    before = (base / "native.json").read_text()
    tiny["tests.tiny"] = tiny_group(1.0 + 1e-6)

    def interrupted(source, target):        # Ctrl-C after the new baseline's temporary file
        assert Path(source).exists()
        raise KeyboardInterrupt
    monkeypatch.setattr(baseline, "os", SimpleNamespace(getpid=os.getpid, replace=interrupted))
    with pytest.raises(KeyboardInterrupt):
        main(["tiny", "--update-baseline", "--out", str(tmp_path / "out2"), "--baseline", str(base)])
    assert [p.name for p in base.iterdir()] == ["native.json"]
    assert (base / "native.json").read_text() == before


def test_out_must_not_be_a_folder_of_other_files(tmp_path, capsys):
    precious = tmp_path / "precious.txt"
    precious.write_text("keep")
    assert main(["analytical", "--out", str(tmp_path)]) == 2
    assert capsys.readouterr().err == (f"out: a report folder (absent, empty or an earlier "
                                       f"report), got '{tmp_path}', which holds files and no "
                                       f"report manifest (summary.json with its file list)\n")
    assert main(["analytical", "--out", str(precious)]) == 2
    assert precious.read_text() == "keep"


def test_summary_json_has_no_infinities(tmp_path, tiny):
    class Infinite:
        @staticmethod
        def run(options):
            result = GroupResult()
            result.checks.append(gate("tiny.inf", "tiny", "q", "r", 1.0, 0.0, 0.5))
            return result
    tiny["tests.tiny"] = Infinite
    out = tmp_path / "out"
    assert main(["tiny", "--out", str(out), "--baseline", str(tmp_path / "none"),
                 "--update-baseline"]) == 1
    row = [c for c in json.loads((out / "summary.json").read_text())["checks"]
           if c["id"] == "tiny.inf"][0]
    assert (row["status"], row["error"]) == ("fail", None)


def test_groups_run_concurrently_on_a_local_cluster_as_they_run_alone():
    """Two groups as tasks on 2 worker processes: the same rows and native values as one after
    the other here, in registry order, whichever finishes first."""
    from crosscheck.core.group import GroupOptions
    from crosscheck.core.runner import run_groups

    tiny = registry.Group("tiny", "a test group", tiny_group(2.0).run)
    groups = [registry.groups()["analytical"], tiny]
    seen = []
    parallel = run_groups(groups, GroupOptions(), workers=2, on_done=lambda run: seen.append(run.name))
    serial = run_groups(groups, GroupOptions(), workers=1)
    assert [r.name for r in parallel] == ["analytical", "tiny"] and sorted(seen) == ["analytical", "tiny"]
    for a, b in zip(parallel, serial):
        assert a.result.native == b.result.native and a.counts == b.counts
        assert [c.as_dict() for c in a.result.checks] == [c.as_dict() for c in b.result.checks]
