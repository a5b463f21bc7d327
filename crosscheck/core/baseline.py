"""The committed baseline of native (ujfe-only) quantities and the regression gates against it.

``reports/baseline/native.json`` holds every native quantity of a complete run; a quantity
that moved by more than ``REGRESSION_RTOL`` relative, vanished or is new fails its group's
baseline gate. ``--update-baseline`` accepts a run's quantities, atomically.
"""
from __future__ import annotations

import json
import math
import os
from datetime import datetime, timezone
from pathlib import Path

import pandas as pd

from crosscheck.core.provenance import ROOT, git_commit
from crosscheck.core.records import Check, error_row, gate
from crosscheck.core.runner import GroupRun
from ujfe.errors import InputError

DEFAULT_BASELINE = ROOT / "reports" / "baseline"
REGRESSION_RTOL = 1e-9          # relative change of a native quantity that counts as moved
REGRESSION_ATOL = 1e-12         # floor for quantities that are (near) zero


def load_baseline(directory: Path) -> dict[str, float] | None:
    """The baseline's native quantities, None when there is no baseline file."""
    path = directory / "native.json"
    if not path.exists():
        return None
    try:
        return {str(k): float(v) for k, v in json.loads(path.read_text())["quantities"].items()}
    except (ValueError, KeyError, TypeError, AttributeError) as error:
        raise InputError(f"baseline: a native.json written by --update-baseline, {path} is "
                         f"malformed ({type(error).__name__}: {error})") from None


def regression_change(value: float, old: float) -> float:
    """|new − old| / |old|; for an old value of exactly 0, |new| / ``REGRESSION_ATOL`` × rtol,
    so that a zero stays gated at ``REGRESSION_ATOL`` absolute."""
    if old == 0.0:
        return abs(value) / REGRESSION_ATOL * REGRESSION_RTOL
    return abs(value - old) / abs(old)


def compare_with_baseline(runs: list[GroupRun], baseline: dict[str, float] | None,
                          complete: dict[str, bool] | None = None
                          ) -> tuple[list[Check], pd.DataFrame]:
    """One gate row per group (the count of native quantities that moved, vanished or are
    not in the baseline: 0 to pass), one row per moved quantity, and the table of them.

    ``baseline`` None (no baseline file) is itself an error row: nothing could be compared.
    ``complete[group]`` False (the group ran with non-default options, e.g. other angles or
    ``--quick``) compares what was computed and neither misses what was not asked for nor
    counts what the baseline does not hold.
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
        expect_all = (complete or {}).get(run.name, True) and run.counts.get("error", 0) == 0
        counts = {"moved": 0, "missing": 0, "new": 0}
        for key, value in sorted(current.items()):
            if key not in old:
                if expect_all:
                    counts["new"] += 1
                rows.append({"quantity": key, "baseline": math.nan, "now": value,
                             "rel_change": math.nan, "status": "new"})
                continue
            change = regression_change(value, old[key])
            if not change <= REGRESSION_RTOL:
                counts["moved"] += 1
                rows.append({"quantity": key, "baseline": old[key], "now": value,
                             "rel_change": change, "status": "moved"})
                checks.append(gate(f"baseline.{key}", "baseline", "native quantity", "baseline",
                                   value, old[key], REGRESSION_RTOL, error=change,
                                   detail="moved since the baseline"))
        for key in (k for k in old if k not in current) if expect_all else ():
            counts["missing"] += 1
            rows.append({"quantity": key, "baseline": old[key], "now": math.nan,
                         "rel_change": math.nan, "status": "missing"})
        total = sum(counts.values())
        checks.append(gate(f"baseline.{run.name}", "baseline",
                           "native quantities moved, missing or not in the baseline", "baseline",
                           total, 0, 0, "abs",
                           f"{len(current)} compared at {REGRESSION_RTOL:g} relative; "
                           + ", ".join(f"{n} {k}" for k, n in counts.items())))
    return checks, pd.DataFrame(rows, columns=["quantity", "baseline", "now", "rel_change", "status"])


def update_baseline(directory: Path, runs: list[GroupRun]) -> Path:
    """Replace the run groups' quantities in the baseline (others kept), atomically."""
    quantities = load_baseline(directory) or {}
    for run in runs:
        quantities = {k: v for k, v in quantities.items() if not k.startswith(f"{run.name}.")}
        quantities.update(run.result.native)
    directory.mkdir(parents=True, exist_ok=True)
    target = directory / "native.json"
    text = json.dumps({"generated": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                       "git_commit": git_commit(), "rtol": REGRESSION_RTOL,
                       "quantities": dict(sorted(quantities.items()))}, indent=1) + "\n"
    tmp = directory / f".native.json.tmp-{os.getpid()}"
    try:
        tmp.write_text(text)
        os.replace(tmp, target)
    finally:                    # an interrupt or a full disk leaves the old baseline, no temp
        tmp.unlink(missing_ok=True)
    return target
