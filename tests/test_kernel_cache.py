"""The kernels' disk cache is keyed on the whole kernel package; the structural assumption is checked."""

import importlib

import numpy as np
import pytest
from numba.core import types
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


def _save_entries(path: str, tag: int, count: int) -> None:
    from numba.core import caching

    from halfcar import _kernels  # noqa: F401  (installs the lock)

    cache_file = caching.IndexDataCacheFile(path, "shared", "stamp")
    for i in range(count):
        cache_file.save((tag, i), f"{tag}:{i}")


def test_cache_index_updates_are_atomic_across_processes(tmp_path):
    """The parallel warm-up compiles in two processes that save entries of the same functions.

    numba updates an index by load, modify, save: without the directory lock
    two processes saving at once lose entries, or give two the same data file.
    """
    import multiprocessing

    from numba.core import caching

    ctx = multiprocessing.get_context("spawn")
    procs = [ctx.Process(target=_save_entries, args=(str(tmp_path), tag, 60)) for tag in range(3)]
    for proc in procs:
        proc.start()
    for proc in procs:
        proc.join(120)
        assert proc.exitcode == 0
    cache_file = caching.IndexDataCacheFile(str(tmp_path), "shared", "stamp")
    for tag in range(3):
        for i in range(60):
            assert cache_file.load((tag, i)) == f"{tag}:{i}"


def test_each_kernel_is_built_once():
    """A literal between kernels, another array layout, an int for a float: each is one more compile.

    Every entry point Python calls has one build for everything this test
    runs (a single run on a sine and on a profile road, a sweep on threads
    and on one thread, a continuation with chord steps).  The time-stepping
    loop, compiled into them, has two builds in the disk cache: the general
    one and the sweep's, specialised to harmonic roads without recording.
    (Six builds of the loop once took two thirds of a fresh install's compile.)
    """
    from halfcar import Road, bump_profile, drive, frequency_grid, simulate, steady_sweep
    from halfcar._kernels import drivers
    from halfcar.solver import steady_peaks

    simulate(TABLE1, Road.equal(0.05, 20), 2.0, 11)
    simulate(TABLE1, Road(y01=0.1, y02=0.02, omega=9, phase=0.5), 1.0, 5, initial="steady")
    drive(TABLE1, bump_profile(0.5, 0.05, dx=0.05, lead_in=0.1, lead_out=0.2), 30)
    omegas = frequency_grid(5, 80, 12)
    steady_peaks(TABLE1, 0.1, 0.1, omegas, 20 / omegas)
    steady_peaks(TABLE1, 0.1, 0.1, omegas, 20 / omegas, serial=True)
    steady_sweep(TABLE1, 0.1, omega=frequency_grid(1, 100, 40))
    for kernel in (drivers.run, drivers.shoot, drivers.sweep):
        # (A kernel compiled in this process also lists the builds its callers made: the sweep's of `run`,
        # with literal arguments.  Python's calls never pass literals.)
        from_python = [sig for sig in kernel.signatures if not any(isinstance(a, types.Literal) for a in sig)]
        assert len(from_python) == 1, (kernel.py_func.__qualname__, kernel.signatures)
    assert len(drivers.integrate._cache._cache_file._load_index()) == 2
