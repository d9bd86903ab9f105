"""The one-way flow: params -> model -> solver -> analysis -> figures -> ui -> app."""

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "halfcar"
# Each layer may import only layers to its left.
ORDER = ["params", "roads", "model", "_kernels", "flow", "solver", "drive", "analysis", "studies", "tables",
         "cache", "figures", "reproduce", "warmup", "ui"]
CORE = ["params", "roads", "model", "_kernels", "flow", "solver", "drive", "analysis", "studies", "tables",
        "cache", "__main__"]


def _package(path):
    """The package a module's relative imports start from: halfcar/ui/views/time.py -> halfcar.ui.views.

    (For an ``__init__.py`` that is its own folder, the same rule.)
    """
    return list(path.relative_to(ROOT).parts[:-1])


def _imports(path):
    tree = ast.parse(path.read_text())
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: ..solver in halfcar/figures/time.py -> halfcar.solver
                package = _package(path)
                base = package[: len(package) - (node.level - 1)]
                found.add(".".join(base + ([node.module] if node.module else [])))
            else:
                found.add(node.module or "")
    return found


def _layer(module):
    name = module.removeprefix("halfcar.").split(".")[0]
    return name if name in ORDER else None


def _files(name):
    """The source files of layer ``name``: ``name.py``, or every module of the package ``name/``."""
    module = PACKAGE / f"{name}.py"
    return [module] if module.exists() else sorted((PACKAGE / name).rglob("*.py"))


def test_core_modules_import_neither_plotly_nor_dash():
    for name in CORE:
        for path in _files(name):
            roots = {imp.split(".")[0] for imp in _imports(path)}
            rel = path.relative_to(PACKAGE).as_posix()
            assert not roots & {"plotly", "dash"}, f"{rel} imports {roots & {'plotly', 'dash'}}"


def test_importing_the_package_loads_no_plotly_or_dash():
    code = ("import sys, halfcar, halfcar.solver, halfcar.analysis, halfcar.cache, halfcar.__main__; "
            "bad = [m for m in ('plotly', 'dash') if m in sys.modules]; print(bad); sys.exit(bool(bad))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_only_figures_imports_plotly_and_only_ui_imports_dash():
    for path in PACKAGE.rglob("*.py"):
        roots = {imp.split(".")[0] for imp in _imports(path)}
        rel = path.relative_to(PACKAGE).as_posix()
        if "plotly" in roots:
            assert rel.startswith("figures/"), f"{rel} imports plotly"
        if "dash" in roots:
            assert rel.startswith("ui/"), f"{rel} imports dash"


def test_the_packages_are_where_the_checks_look():
    """The figures and the views are packages (a stray figures.py would be shadowed), and scanned."""
    scanned = {p.relative_to(PACKAGE).as_posix() for p in PACKAGE.rglob("*.py")}
    assert not (PACKAGE / "figures.py").exists()
    assert {"figures/__init__.py", "figures/theme.py", "ui/views/__init__.py", "ui/views/base.py"} <= scanned
    plotly_users = {rel for rel in scanned if "plotly" in {i.split(".")[0] for i in _imports(PACKAGE / rel)}}
    assert any(rel.startswith("figures/") for rel in plotly_users)


def test_views_do_not_import_the_page():
    """Inside ui: state -> views -> layout -> callbacks; a view never imports the page built from it."""
    page = {"halfcar.ui.layout", "halfcar.ui.callbacks", "halfcar.ui.studies"}
    for path in (PACKAGE / "ui" / "views").glob("*.py"):
        assert not _imports(path) & page, f"ui/views/{path.name} imports {_imports(path) & page}"


def test_relative_imports_are_resolved_from_their_package():
    assert "halfcar.solver" in _imports(PACKAGE / "figures" / "time.py")
    assert "halfcar.figures.theme" in _imports(PACKAGE / "figures" / "__init__.py")
    assert "halfcar.ui.state" in _imports(PACKAGE / "ui" / "views" / "base.py")


def test_one_way_flow():
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE).as_posix()
        own = _layer("halfcar." + rel.removesuffix(".py").replace("/", "."))
        if own is None:
            continue
        for imp in _imports(path):
            if not imp.startswith("halfcar."):
                continue
            other = _layer(imp)
            if other is None or other == own:
                continue
            assert ORDER.index(other) < ORDER.index(own), f"{rel} ({own}) imports {imp} ({other})"
