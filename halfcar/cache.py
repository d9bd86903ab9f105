"""On-disk memoisation of solver and analysis results (diskcache).

The key of an entry is the function, every argument (dataclasses field by
field, floats bit-exactly) and a fingerprint of the package: its version and
the source of every module that computes numbers.  Change the numerics and
old entries are simply never found again, so the cache cannot serve a stale
result.  A cache directory that is corrupt or vanishes is rebuilt; a cache
that cannot be used at all degrades to computing without one.
"""

from __future__ import annotations

import dataclasses
import hashlib
import logging
import os
import shutil
import sqlite3
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import diskcache
import numpy as np
import platformdirs

from . import __version__

__all__ = ["DEFAULT_SIZE_LIMIT", "ResultCache", "cache_directory", "default_cache", "fingerprint"]

#: Size limit of the cache directory [bytes]; least recently used entries are evicted.
DEFAULT_SIZE_LIMIT = 512 * 2**20

#: Sources of every number the cache can hold (files, or folders of modules), relative to the package.
_NUMERIC_SOURCES = ("params.py", "roads.py", "model.py", "flow.py", "solver.py", "drive.py", "_kernels",
                    "analysis", "studies.py")
_log = logging.getLogger(__name__)
T = TypeVar("T")


def cache_directory() -> Path:
    """``$HALFCAR_CACHE_DIR`` if set, else the user's cache directory for halfcar."""
    env = os.environ.get("HALFCAR_CACHE_DIR")
    return Path(env) if env else Path(platformdirs.user_cache_dir("halfcar")) / "results"


def fingerprint() -> str:
    """Package version plus a hash of the numerical modules' source."""
    digest = hashlib.sha256(__version__.encode())
    here = Path(__file__).parent
    for name in _NUMERIC_SOURCES:
        source = here / name
        for path in sorted(source.glob("*.py")) if source.is_dir() else [source]:
            if path.exists():
                digest.update(str(path.relative_to(here)).encode())
                digest.update(path.read_bytes())
    return f"{__version__}+{digest.hexdigest()[:16]}"


def _canonical(value: Any) -> Any:
    """A hashable, exact, order-stable description of an argument."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return (type(value).__qualname__,
                tuple((f.name, _canonical(getattr(value, f.name))) for f in dataclasses.fields(value)))
    if isinstance(value, bool | int | str) or value is None:
        return value
    if isinstance(value, float):
        return float(value).hex()
    if isinstance(value, np.ndarray):
        arr = np.ascontiguousarray(value)
        return ("ndarray", arr.dtype.str, arr.shape, hashlib.sha256(arr.tobytes()).hexdigest())
    if isinstance(value, np.generic):
        return _canonical(value.item())
    if isinstance(value, list | tuple):
        return (type(value).__name__, tuple(_canonical(v) for v in value))
    if isinstance(value, dict):
        return ("dict", tuple(sorted((str(k), _canonical(v)) for k, v in value.items())))
    raise TypeError(f"cannot build a cache key from {type(value).__name__}")


class ResultCache:
    """Memoise pure functions of validated parameters on disk.

    Parameters
    ----------
    directory : path-like, optional
        where the cache lives; default :func:`cache_directory`.
    size_limit : int
        size bound [bytes]; diskcache evicts least-recently-used entries beyond it.
    """

    def __init__(self, directory: str | os.PathLike | None = None, size_limit: int = DEFAULT_SIZE_LIMIT):
        self.directory = Path(directory) if directory is not None else cache_directory()
        self.size_limit = size_limit
        self._fingerprint = fingerprint()
        self._lock = threading.Lock()
        self._cache: diskcache.Cache | None = None

    def _open(self) -> diskcache.Cache | None:
        if self._cache is not None and Path(self._cache.directory).exists():
            return self._cache
        with self._lock:
            try:
                self._cache = diskcache.Cache(str(self.directory), size_limit=self.size_limit,
                                              eviction_policy="least-recently-used")
            except (sqlite3.DatabaseError, OSError) as exc:
                _log.warning("cache at %s unusable (%s); rebuilding it", self.directory, exc)
                shutil.rmtree(self.directory, ignore_errors=True)
                try:
                    self._cache = diskcache.Cache(str(self.directory), size_limit=self.size_limit,
                                                  eviction_policy="least-recently-used")
                except (sqlite3.DatabaseError, OSError) as exc2:
                    _log.warning("cache disabled: %s", exc2)
                    self._cache = None
        return self._cache

    def key(self, func: Callable[..., Any], args: tuple, kwargs: dict) -> str:
        """The entry key of ``func(*args, **kwargs)``."""
        description = (self._fingerprint, func.__module__, func.__qualname__,
                       _canonical(tuple(args)), _canonical(kwargs))
        return hashlib.sha256(repr(description).encode()).hexdigest()

    def lookup(self, func: Callable[..., T], *args: Any, **kwargs: Any) -> tuple[T | None, bool]:
        """``(result, True)`` if the cache holds ``func(*args, **kwargs)``, else ``(None, False)``.

        Never computes: for a view that draws a slow result only once it exists.
        """
        cache = self._open()
        if cache is None:
            return None, False
        try:
            found = cache.get(self.key(func, args, kwargs), default=None, retry=True)
        except Exception as exc:  # a corrupt entry is as good as none
            _log.warning("cache read failed (%s)", exc)
            return None, False
        return found, found is not None

    def call(self, func: Callable[..., T], *args: Any, **kwargs: Any) -> tuple[T, bool]:
        """``func(*args, **kwargs)``, from the cache when possible.

        Returns
        -------
        result, hit : (T, bool)
            the result and whether it came from the cache.
        """
        key = self.key(func, args, kwargs)
        cache = self._open()
        if cache is not None:
            try:
                found = cache.get(key, default=None, retry=True)
            except Exception as exc:  # corrupt entry or database: recompute and rebuild
                _log.warning("cache read failed (%s); rebuilding", exc)
                self.clear(rebuild=True)
                found = None
            if found is not None:
                return found, True
        result = func(*args, **kwargs)
        cache = self._open()
        if cache is not None:
            try:
                cache.set(key, result, retry=True)
            except Exception as exc:
                _log.warning("cache write failed (%s)", exc)
        return result, False

    def clear(self, rebuild: bool = False) -> None:
        """Empty the cache (``rebuild``: remove the directory and start afresh)."""
        with self._lock:
            if self._cache is not None:
                try:
                    self._cache.close()
                except Exception:
                    pass
                self._cache = None
            if rebuild:
                shutil.rmtree(self.directory, ignore_errors=True)
        if not rebuild:
            cache = self._open()
            if cache is not None:
                cache.clear()


_default: ResultCache | None = None


def default_cache() -> ResultCache:
    """The process-wide cache at :func:`cache_directory` (created on first use)."""
    global _default
    if _default is None:
        _default = ResultCache()
    return _default
