"""Running check groups and writing their report: summary.json, summary.md, CSV, PNG.

The report folder is written whole into a temporary sibling and renamed into place, so an
interrupted run leaves the previous report intact. Native quantities are compared with the
committed baseline (``reports/baseline/native.json``) at ``REGRESSION_RTOL``.
"""
from __future__ import annotations

import importlib
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import time
import traceback
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import pandas as pd  # noqa: E402

from crosscheck.group import GroupOptions, GroupResult  # noqa: E402
from crosscheck.records import Check, checks_frame, error_row, gate  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_OUT = ROOT / "reports" / "latest"
DEFAULT_BASELINE = ROOT / "reports" / "baseline"
REGRESSION_RTOL = 1e-9          # relative change of a native quantity that counts as moved
REGRESSION_ATOL = 1e-12         # floor for quantities that are (near) zero
MD_ROWS = 30                    # rows per table in summary.md; the CSV has them all

GROUPS = {
    "analytical": (("crosscheck.analytical",), "native model against closed forms and contracts"),
    "kinematics": (("crosscheck.kinematics",), "Cardan kinematics: closed form vs Pinocchio and exudyn"),
    "modal": (("crosscheck.modal", "crosscheck.inclined"),
              "flexible joint, parallel and inclined: ujfe vs exudyn (frequencies, MAC, compliance)"),
    "frf": (("crosscheck.frf",), "damping, FRFs, dynamic stiffness and superelement"),
    "study": (("crosscheck.study",), "the study's Tables 4.3/4.4 and claims C1–C6 beside ours"),
}


@dataclass
class GroupRun:
    name: str
    result: GroupResult
    seconds: float
    counts: dict = field(default_factory=dict)


def run_group(name: str, options: GroupOptions) -> GroupRun:
    """Run every module of a group; an import failure or exception becomes an error row."""
    merged = GroupResult()
    start = time.perf_counter()
    for module_name in GROUPS[name][0]:
        try:
            part = importlib.import_module(module_name).run(options)
        except Exception as error:
            if _is_input_error(error):
                raise
            where = traceback.extract_tb(error.__traceback__)[-1]
            merged.checks.append(error_row(
                f"{name}.{module_name.rsplit('.', 1)[-1]}.run", name, "group run", module_name,
                f"{type(error).__name__}: {error} (at {Path(where.filename).name}:{where.lineno})"))
            continue
        merged.checks += part.checks
        merged.tables.update(part.tables)
        merged.figures.update(part.figures)
        merged.native.update(part.native)
        merged.notes += part.notes
    run = GroupRun(name, merged, time.perf_counter() - start)
    run.counts = {s: sum(c.status == s for c in merged.checks) for s in ("pass", "fail", "error")}
    return run


def _is_input_error(error: Exception) -> bool:
    from ujfe.errors import InputError
    return isinstance(error, InputError)


def load_baseline(directory: Path) -> dict[str, float] | None:
    """The baseline's native quantities, None when there is no baseline file."""
    path = directory / "native.json"
    if not path.exists():
        return None
    try:
        return {str(k): float(v) for k, v in json.loads(path.read_text())["quantities"].items()}
    except (ValueError, KeyError, TypeError, AttributeError) as error:
        from ujfe.errors import InputError
        raise InputError(f"baseline: a native.json written by --update-baseline, {path} is "
                         f"malformed ({type(error).__name__}: {error})") from None


def compare_with_baseline(runs: list[GroupRun], baseline: dict[str, float] | None,
                          complete: bool = True) -> tuple[list[Check], pd.DataFrame]:
    """Gate rows for the native quantities that moved (or vanished), and their table.

    ``baseline`` None (no baseline file) is itself an error row: nothing could be compared.
    ``complete`` False (a run with non-default options, e.g. other angles or ``--quick``)
    compares what was computed and does not miss what was not asked for.
    """
    checks, rows = [], []
    if baseline is None:
        checks.append(error_row("baseline.file", "baseline", "native quantities", "baseline",
                                "no baseline native.json (create it with --update-baseline)"))
        baseline = {}
    for run in runs:
        prefix = f"{run.name}."
        current = run.result.native
        old = {k: v for k, v in baseline.items() if k.startswith(prefix)}
        # a group that errored, or a partial run, cannot be expected to compute everything
        expect_all = complete and run.counts.get("error", 0) == 0
        moved = 0
        for key, value in sorted(current.items()):
            if key not in old:
                rows.append({"quantity": key, "baseline": math.nan, "now": value,
                             "rel_change": math.nan, "status": "new"})
                continue
            change = abs(value - old[key]) / max(abs(old[key]), REGRESSION_ATOL / REGRESSION_RTOL)
            if not change <= REGRESSION_RTOL:
                moved += 1
                rows.append({"quantity": key, "baseline": old[key], "now": value,
                             "rel_change": change, "status": "moved"})
                checks.append(gate(f"baseline.{key}", "baseline", "native quantity", "baseline",
                                   value, old[key], REGRESSION_RTOL, detail="moved since the baseline"))
        missing = [k for k in old if k not in current] if expect_all else []
        if missing:
            for key in missing:
                rows.append({"quantity": key, "baseline": old[key], "now": math.nan,
                             "rel_change": math.nan, "status": "missing"})
                checks.append(error_row(f"baseline.{key}", "baseline", "native quantity",
                                        "baseline", "in the baseline but no longer computed"))
        if not moved and not missing:
            checks.append(gate(f"baseline.{run.name}", "baseline", "native quantities moved",
                               "baseline", 0, 0, 0, "abs",
                               f"{len(current)} quantities within {REGRESSION_RTOL:g} relative"))
    return checks, pd.DataFrame(rows, columns=["quantity", "baseline", "now", "rel_change", "status"])


def versions() -> dict[str, str]:
    found = {"python": platform.python_version()}
    for name, module in (("numpy", "numpy"), ("scipy", "scipy"), ("pandas", "pandas"),
                         ("matplotlib", "matplotlib"), ("exudyn", "exudyn"), ("pin", "pinocchio")):
        try:
            found[name] = str(importlib.import_module(module).__version__)
        except Exception as error:          # an engine missing is reported, and its checks error
            found[name] = f"unavailable ({type(error).__name__})"
    return found


def git_commit() -> str:
    try:
        done = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True, timeout=10)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return done.stdout.strip() + ("+dirty" if dirty else "") if done.returncode == 0 else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _markdown(frame: pd.DataFrame, rows: int = MD_ROWS) -> str:
    shown = frame.head(rows)
    text = shown.to_markdown(index=False, floatfmt=".6g")
    if len(frame) > rows:
        text += f"\n\n… {len(frame) - rows} more rows in the CSV."
    return text


def summary_markdown(runs: list[GroupRun], checks: pd.DataFrame, regressions: pd.DataFrame,
                     meta: dict, tables: dict[str, str], figures: dict[str, str]) -> str:
    """summary.md: the headline verdict and table first, then one section per group."""
    total = len(checks)
    passed = int((checks["status"] == "pass").sum()) if total else 0
    verdict = "PASS" if meta["passed"] else "FAIL"
    headline = pd.DataFrame([{
        "group": r.name, "gates": len(r.result.checks), "pass": r.counts["pass"],
        "fail": r.counts["fail"], "error": r.counts["error"],
        "worst error / tolerance": _worst_ratio(r.result.checks), "seconds": round(r.seconds, 1)}
        for r in runs])
    baseline_rows = checks[checks["group"] == "baseline"] if total else checks
    lines = [f"# Crosscheck: {verdict} — {passed} of {total} gates pass", "",
             f"Commit `{meta['git_commit']}`, generated {meta['generated']}; "
             + ", ".join(f"{k} {v}" for k, v in meta["versions"].items()) + ".", "",
             "| | |", "|---|---|",
             f"| regression baseline | {int((baseline_rows['status'] != 'pass').sum())} native "
             f"quantities moved or missing (tolerance {REGRESSION_RTOL:g} relative) |", "",
             headline.to_markdown(index=False, floatfmt=".3g"), ""]
    moved = regressions[regressions["status"] != "new"]
    lines += ["## Regressions against the baseline", "",
              _markdown(moved) if len(moved) else "Nothing moved.", ""]
    new = regressions[regressions["status"] == "new"]
    if len(new):
        lines += [f"{len(new)} native quantities are not in the baseline yet "
                  f"(`--update-baseline` adds them).", ""]
    for run in runs:
        lines += [f"## {run.name}: {GROUPS[run.name][1]}", "",
                  f"{run.counts['pass']} pass, {run.counts['fail']} fail, "
                  f"{run.counts['error']} error, {run.seconds:.1f} s. "
                  f"All rows: [checks_{run.name}.csv](checks_{run.name}.csv).", ""]
        for note in run.result.notes:
            lines += [note, ""]
        own = checks[checks["group"] == run.name]
        if len(own):
            lines += [_markdown(own[["id", "value", "expected", "error", "error_kind",
                                     "tolerance", "status", "detail"]]), ""]
        for name in run.result.tables:
            lines += [f"### {name}", "", tables[name], "", f"[{name}.csv]({name}.csv)", ""]
        for name in run.result.figures:
            lines += [f"![{name}]({figures[name]})", ""]
    return "\n".join(lines)


def _worst_ratio(checks: list[Check]) -> float:
    ratios = [math.inf if c.status == "error" or c.error is None else
              (c.error / c.tolerance if c.tolerance > 0 else (math.inf if c.error > 0 else 0.0))
              for c in checks]
    return max(ratios, default=0.0)


def write_report(out: Path, runs: list[GroupRun], extra_checks: list[Check],
                 regressions: pd.DataFrame) -> dict:
    """Write the report folder atomically; return the summary dictionary."""
    all_checks = [c for r in runs for c in r.result.checks] + extra_checks
    frame = checks_frame(all_checks)
    meta = {"generated": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "git_commit": git_commit(), "versions": versions(),
            "passed": bool(all_checks) and all(c.status == "pass" for c in all_checks)}
    summary = {**meta, "checks": [c.as_dict() for c in all_checks],
               "groups": {r.name: {"seconds": round(r.seconds, 3), **r.counts} for r in runs}}
    out = out.resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.parent / f".{out.name}.tmp-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    try:
        tables_md, figures = {}, {}
        for run in runs:
            checks_frame(run.result.checks).to_csv(tmp / f"checks_{run.name}.csv", index=False)
            for name, table in run.result.tables.items():
                table.to_csv(tmp / f"{name}.csv", index=False)
                tables_md[name] = _markdown(table)
                (tmp / f"{name}.md").write_text(tables_md[name] + "\n")
            for name, figure in run.result.figures.items():
                figure.savefig(tmp / f"{name}.png", dpi=110, bbox_inches="tight")
                figures[name] = f"{name}.png"
        regressions.to_csv(tmp / "regressions.csv", index=False)
        (tmp / "summary.json").write_text(json.dumps(summary, indent=1, default=_json_value))
        (tmp / "summary.md").write_text(summary_markdown(runs, frame, regressions, meta,
                                                         tables_md, figures) + "\n")
        old = out.parent / f".{out.name}.old-{os.getpid()}"
        if out.exists():
            out.rename(old)
        tmp.rename(out)
        shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return summary


def _json_value(value):
    if hasattr(value, "item"):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def update_baseline(directory: Path, runs: list[GroupRun]) -> Path:
    """Replace the run groups' quantities in the baseline (others kept), atomically."""
    quantities = load_baseline(directory) or {}
    for run in runs:
        quantities = {k: v for k, v in quantities.items() if not k.startswith(f"{run.name}.")}
        quantities.update(run.result.native)
    directory.mkdir(parents=True, exist_ok=True)
    target = directory / "native.json"
    tmp = directory / f".native.json.tmp-{os.getpid()}"
    tmp.write_text(json.dumps({"generated": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                               "git_commit": git_commit(), "rtol": REGRESSION_RTOL,
                               "quantities": dict(sorted(quantities.items()))}, indent=1) + "\n")
    os.replace(tmp, target)
    return target


def progress(run: GroupRun, index: int, total: int, stream=sys.stderr) -> None:
    c = run.counts
    stream.write(f"[{index}/{total}] {run.name:<11} {run.seconds:7.1f} s   {c['pass']} pass, "
                 f"{c['fail']} fail, {c['error']} error\n")
    stream.flush()
