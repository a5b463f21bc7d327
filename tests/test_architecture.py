"""The shape of the code: sub-packages whose dependencies point one way, no import circle,
every module importable, and the lint clean.

The layers, highest first; a package may import the ones below it (and ujfe's ``errors``,
``validate`` and ``types`` are importable from anywhere), never one above or beside it unless
listed.
"""
import ast
import importlib
import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
# package -> the project packages it may import
ALLOWED = {
    "ujfe.fe": set(),
    "ujfe.joint": {"ujfe.fe"},
    "ujfe.analysis": {"ujfe.fe", "ujfe.joint"},
    "ujfe.drive": {"ujfe.analysis", "ujfe.joint"},
    "ujfe.io": {"ujfe.analysis", "ujfe.fe"},
    "ujfe.cli": {"ujfe", "ujfe.analysis", "ujfe.drive", "ujfe.fe", "ujfe.io", "ujfe.joint"},
    "ujfe.__main__": {"ujfe.cli"},
    "ujfe": {"ujfe.analysis", "ujfe.joint"},
    "crosscheck.core": {"ujfe.analysis"},      # the local cluster (analysis.cluster)
    "crosscheck.engines": set(),
    "crosscheck.compare": {"crosscheck.core", "crosscheck.engines", "ujfe.analysis"},
    "crosscheck.groups": {"crosscheck.core", "crosscheck.engines", "crosscheck.compare",
                          "ujfe", "ujfe.analysis", "ujfe.fe", "ujfe.joint", "ujfe.drive"},
    "crosscheck.__main__": {"crosscheck.core", "ujfe.analysis", "ujfe.cli"},
    "crosscheck": set(),
}
BASE = {"ujfe.errors", "ujfe.validate", "ujfe.types"}


def project_modules() -> dict[str, pathlib.Path]:
    found = {}
    for top in ("ujfe", "crosscheck"):
        for path in (ROOT / top).rglob("*.py"):
            parts = path.relative_to(ROOT).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            found[name] = path
    return found


MODULES = project_modules()


def imports(path: pathlib.Path) -> set[str]:
    """Project modules imported anywhere in the file (deferred imports included)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [f"{node.module}.{a.name}" for a in node.names]
            out |= {n for n in names if n in MODULES} or ({node.module} & set(MODULES))
            if node.module in MODULES:
                out.add(node.module)
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name in MODULES}
    return out


def package(module: str) -> str:
    """The layer a module belongs to: its sub-package, or the module itself at the top."""
    parts = module.split(".")
    return ".".join(parts[:2]) if len(parts) > 1 else parts[0]


GRAPH = {m: imports(p) for m, p in MODULES.items()}


def test_every_package_imports_only_the_layers_below_it():
    wrong = []
    for module, targets in GRAPH.items():
        layer = package(module)
        for target in targets:
            other = package(target)
            if other == layer or target in BASE or other in BASE:
                continue
            if other not in ALLOWED[layer]:
                wrong.append(f"{module} imports {target}")
    assert not wrong


def test_no_import_circle_between_modules():
    state, stack, circles = {}, [], []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for n in GRAPH[m]:
            # a package's own __init__ is imported with any of its modules, and a package
            # naming its submodules (``from ujfe.cli import modal``) names itself: no edge back
            if m.startswith(n + ".") or n == m:
                continue
            if state.get(n) == "open":
                circles.append(stack[stack.index(n):] + [n])
            elif n not in state:
                visit(n)
        stack.pop()
        state[m] = "done"

    for m in sorted(GRAPH):
        if m not in state:
            visit(m)
    assert not circles


@pytest.mark.parametrize("module", sorted(m for m in MODULES if not m.endswith("__main__")))
def test_every_module_imports(module):
    """A module no test imports (a check group, say) still fails here on a broken import."""
    importlib.import_module(module)


def test_the_layer_check_fires_on_an_upward_import():
    """Planted: fe importing the joint builder is refused."""
    GRAPH["ujfe.fe.assembly"].add("ujfe.joint.builder")
    try:
        with pytest.raises(AssertionError):
            test_every_package_imports_only_the_layers_below_it()
    finally:
        GRAPH["ujfe.fe.assembly"].discard("ujfe.joint.builder")


def test_the_circle_check_fires_on_a_circle():
    GRAPH["ujfe.fe.mesh"].add("ujfe.fe.assembly")
    try:
        with pytest.raises(AssertionError):
            test_no_import_circle_between_modules()
    finally:
        GRAPH["ujfe.fe.mesh"].discard("ujfe.fe.assembly")


def test_ruff_is_clean():
    ruff = shutil.which("ruff") or str(pathlib.Path(sys.executable).parent / "ruff")
    done = subprocess.run([ruff, "check", "ujfe", "crosscheck", "tests", "bench"], cwd=ROOT,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
