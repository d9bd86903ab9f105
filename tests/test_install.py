"""The Makefile's install: halfcar is installed into the environment, usable from any directory.

CI runs `.ci/run` in a fresh clone, whose `make test` creates `.venv` from nothing with the Makefile's
install step; this test, run in that environment, then imports the package from elsewhere.
"""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_import_from_another_directory(tmp_path):
    proc = subprocess.run([sys.executable, "-c", "import halfcar; print(halfcar.__file__)"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120, env={"PATH": "/usr/bin:/bin"})
    assert proc.returncode == 0, proc.stderr
    assert Path(proc.stdout.strip()).resolve() == ROOT / "halfcar" / "__init__.py"  # editable: this checkout


def test_the_readme_snippet_runs_from_another_directory(tmp_path):
    readme = (ROOT / "README.md").read_text()
    snippet = readme.split("## The package", 1)[1].split("```python", 1)[1].split("```", 1)[0]
    proc = subprocess.run([sys.executable, "-c", snippet], cwd=tmp_path, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr


def test_cli_from_another_directory(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "halfcar", "speed", "--omega", "6", "--wavelength", "8"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=120)
    table = [line for line in proc.stdout.splitlines() if not line.startswith("#")]
    assert proc.returncode == 0 and table[0] == "wavelength,speed_kmh", proc.stderr
    assert table[1].startswith("8.0,27.50")
