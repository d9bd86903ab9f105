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
