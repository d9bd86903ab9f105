"""The kernels' disk cache is keyed on the whole kernel package; the structural assumption is checked."""

import importlib

import numpy as np
import pytest
from numba.core.registry import CPUDispatcher

from halfcar import TABLE1
from halfcar._kernels import _compile
from halfcar.flow import check_kinematic
from halfcar.model import mode_systems

MODULES = ["series", "roots", "events", "integrate", "drivers"]


def _dispatchers():
    for name in MODULES:
        module = importlib.import_module(f"halfcar._kernels.{name}")
        for obj in vars(module).values():
            if isinstance(obj, CPUDispatcher) and obj.__module__ == module.__name__:
                yield obj


def test_every_kernel_is_stamped_with_the_whole_package():
    # numba alone stamps a function with its own file: a kernel compiled into
    # another module's would stay stale when its file changes.
    kernels = list(_dispatchers())
    assert len(kernels) > 10
    for kernel in kernels:
        locator = kernel._cache._impl.locator
        assert locator.get_source_stamp() == _compile.STAMP, kernel.py_func.__qualname__


def test_the_stamp_changes_with_any_kernel_source(tmp_path, monkeypatch):
    for name in MODULES:
        (tmp_path / f"{name}.py").write_text(f"# {name}\n")
    monkeypatch.setattr(_compile, "_HERE", str(tmp_path))
    before = _compile._package_stamp()
    (tmp_path / "events.py").write_text("# events, edited\n")
    assert _compile._package_stamp() != before


def test_every_kernel_compiles_with_the_slp_vectoriser():
    assert all(getattr(kernel.compile, "slp", False) for kernel in _dispatchers())


def test_the_kinematic_rows_are_checked():
    systems = mode_systems(TABLE1, 0.1, 0.1)
    check_kinematic(systems.A, systems.forcing, systems.b_const)
    bad = systems.A.copy()
    bad[1, 0, 4] = 1.0 + 1e-16 * 4
    with pytest.raises(ValueError, match="kinematic"):
        check_kinematic(bad, systems.forcing, systems.b_const)
    forcing = systems.forcing.copy()
    forcing[0, 2, 0] = 1e-3
    with pytest.raises(ValueError, match="kinematic"):
        check_kinematic(systems.A, forcing, systems.b_const)
    assert np.all(systems.A[:, :4, 4:] == np.eye(4))
