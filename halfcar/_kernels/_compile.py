"""How the kernels are compiled and cached (numba).

Cache.  numba stamps a cached function with the hash of *its own* source
file only.  A kernel compiled into another -- ``integrate`` (integrate.py)
linked into the sweeps (drivers.py) -- is therefore not recompiled when
``integrate.py`` changes: the cache keeps running the old loop, and the
sweep and a single run disagree (seen: a checkout whose sweep kernels were an
hour older than its time-stepping loop).  Here every function of this
package is stamped with one hash of all its modules, so an edit anywhere
recompiles everything (numba's usual cache directories, ``NUMBA_CACHE_DIR``,
``__pycache__`` or the user-wide cache, are kept).

Parallel compiles.  ``python -m halfcar warmup`` compiles in two processes
at once (:mod:`halfcar.warmup`).  numba updates a function's cache index by
load, modify, save; two processes saving entries of one function at once
could lose one, or number two data files alike.  Every index update and
read here holds a lock on the cache directory (``fcntl.flock``), so that
each is atomic across processes.

Vectorisation.  numba leaves LLVM's SLP vectoriser off by default (it
miscompiled some code in 2023, numba PR 8852), and without it the kernels'
8-row matrix-vector products stay scalar.  It is switched on while *these*
kernels compile, and only then.  It packs independent operations into
vector lanes and never reassociates or fuses them (no fast-math flags), so
the results are bit for bit those of the scalar build.
"""

from __future__ import annotations

import functools
import hashlib
import os

try:
    import fcntl
except ImportError:  # not POSIX: no locking, and the warm-up compiles in one process
    fcntl = None

from numba.core import caching, config
from numba.core.registry import CPUDispatcher

_HERE = os.path.dirname(os.path.abspath(__file__))


def _package_stamp() -> str:
    digest = hashlib.sha256()
    for name in sorted(os.listdir(_HERE)):
        if name.endswith(".py"):
            with open(os.path.join(_HERE, name), "rb") as f:
                digest.update(name.encode() + b"\0" + f.read())
    return "halfcar._kernels:" + digest.hexdigest()


STAMP = _package_stamp()


def _ours(py_file: str) -> bool:
    return os.path.dirname(os.path.abspath(py_file)) == _HERE


class UserProvidedLocator(caching.UserProvidedCacheLocator):
    """``NUMBA_CACHE_DIR``, stamped with the whole package's hash."""

    def get_source_stamp(self):
        return STAMP

    @classmethod
    def from_function(cls, py_func, py_file):
        return super().from_function(py_func, py_file) if _ours(py_file) else None


class InTreeLocator(caching.InTreeCacheLocator):
    """``__pycache__`` next to the sources, stamped with the whole package's hash."""

    def get_source_stamp(self):
        return STAMP

    @classmethod
    def from_function(cls, py_func, py_file):
        return super().from_function(py_func, py_file) if _ours(py_file) else None


class UserWideLocator(caching.UserWideCacheLocator):
    """The user-wide cache (when ``__pycache__`` is not writable), stamped with the whole package's hash."""

    def get_source_stamp(self):
        return STAMP

    @classmethod
    def from_function(cls, py_func, py_file):
        return super().from_function(py_func, py_file) if _ours(py_file) else None


def install_cache_locators() -> None:
    """Put the package-stamped locators first, in numba's order (before any kernel is decorated)."""
    classes = caching.CacheImpl._locator_classes
    for cls in (UserWideLocator, InTreeLocator, UserProvidedLocator):
        if cls not in classes:
            classes.insert(0, cls)


def _locked(method):
    @functools.wraps(method)
    def locked(self, *args):
        try:
            handle = open(os.path.join(self._cache_path, ".halfcar-cache.lock"), "a")
        except OSError:  # a read-only cache directory: nothing is saved there to race with
            return method(self, *args)
        with handle:  # closing the file releases the lock
            fcntl.flock(handle, fcntl.LOCK_EX)
            return method(self, *args)

    locked.halfcar_locked = True
    return locked


def lock_cache_index() -> None:
    """Make every numba cache index update (and read) atomic across processes, by a directory lock."""
    if fcntl is None:
        return
    cls = caching.IndexDataCacheFile
    for name in ("save", "load"):
        method = getattr(cls, name)
        if not getattr(method, "halfcar_locked", False):
            setattr(cls, name, _locked(method))


PARALLEL_COMPILE = fcntl is not None


def _with_slp(compile_):
    @functools.wraps(compile_)
    def compile(sig):
        before = config.SLP_VECTORIZE
        config.SLP_VECTORIZE = 1
        try:
            return compile_(sig)
        finally:
            config.SLP_VECTORIZE = before

    compile.slp = True
    return compile


def vectorise(*modules) -> None:
    """Compile every kernel of ``modules`` with the SLP vectoriser (callees compile inside their callers)."""
    for module in modules:
        for obj in vars(module).values():
            if isinstance(obj, CPUDispatcher) and not getattr(obj.compile, "slp", False):
                obj.compile = _with_slp(obj.compile)
