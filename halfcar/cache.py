"""Memoisation of solver and analysis results: on disk (diskcache), or shared in Redis.

The key of an entry is the function, every argument (dataclasses field by
field, floats bit-exactly) and a fingerprint of the package: its version and
the source of every module that computes numbers.  Change the numerics and
old entries are simply never found again, so the cache cannot serve a stale
result.  A cache directory that is corrupt or vanishes is rebuilt; a cache
that cannot be used at all degrades to computing without one.

With ``HALFCAR_REDIS_URL`` set, the cache at the default location
(:func:`cache_directory`) lives in that Redis instead, so every app host and
worker behind a load balancer shares one set of results: the same keys, a
size bound of its own (least recently used entries are evicted, whatever the
server's ``maxmemory-policy``), and a Redis that is down or slow degrades to
computing, retried after a few seconds.  Entries are pickles: the Redis must
be as private as the Celery broker it usually also is.
"""

from __future__ import annotations

import dataclasses
import hashlib
import logging
import os
import pickle
import shutil
import sqlite3
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import diskcache
import numpy as np
import platformdirs

from . import __version__
from .forksafe import ForkSafeCache

__all__ = ["DEFAULT_SIZE_LIMIT", "RedisStore", "ResultCache", "cache_directory", "default_cache",
           "fingerprint", "shared_url"]

#: Size limit of the cache directory [bytes]; the oldest entries are evicted beyond it.
DEFAULT_SIZE_LIMIT = 512 * 2**20
#: The longest wait for the on-disk store's lock [s] before a call computes without it.
DISK_TIMEOUT = 10.0
#: The on-disk store evicts the oldest stored entries first.  Not the least recently used: diskcache
#: keeps that order by writing each read's time, so every read would take the store's write lock
#: (82 against 20 us a read, measured) and wait behind any writer, a job at low priority included.
EVICTION = "least-recently-stored"

#: Sources of every number the cache can hold (files, or folders of modules), relative to the package.
_NUMERIC_SOURCES = ("params.py", "roads.py", "model.py", "flow.py", "solver.py", "drive.py", "_kernels",
                    "analysis", "studies.py")
_log = logging.getLogger(__name__)
T = TypeVar("T")


def shared_url() -> str | None:
    """``$HALFCAR_REDIS_URL``, or None: the shared cache (and the Celery broker) when set."""
    return os.environ.get("HALFCAR_REDIS_URL") or None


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


#: Atomic write with a least-recently-used bound: the entry, its size in a hash, its last use in a
#: sorted set; the oldest entries are dropped until the total is under the limit.
_SET_SCRIPT = """
local limit = tonumber(ARGV[3])
local size = string.len(ARGV[1])
if size > limit then return 0 end
local old = tonumber(redis.call('HGET', KEYS[3], KEYS[1])) or 0
redis.call('SET', KEYS[1], ARGV[1], 'EX', ARGV[4])
redis.call('ZADD', KEYS[2], ARGV[2], KEYS[1])
redis.call('HSET', KEYS[3], KEYS[1], size)
local total = redis.call('HINCRBY', KEYS[3], '@total', size - old)
local rounds = 0
while total > limit and rounds < 1000 do
  rounds = rounds + 1
  local victims = redis.call('ZRANGE', KEYS[2], 0, 31)
  local dropped = 0
  for _, victim in ipairs(victims) do
    if victim ~= KEYS[1] and total > limit then
      local vsize = tonumber(redis.call('HGET', KEYS[3], victim)) or 0
      redis.call('DEL', victim)
      redis.call('ZREM', KEYS[2], victim)
      redis.call('HDEL', KEYS[3], victim)
      total = redis.call('HINCRBY', KEYS[3], '@total', -vsize)
      dropped = dropped + 1
    end
  end
  if dropped == 0 then break end
end
return 1
"""


class RedisStore:
    """Results in Redis under ``prefix``, bounded to ``size_limit`` bytes (LRU), errors as misses.

    Parameters
    ----------
    url : str
        ``redis://host:port/db``.
    size_limit : int
        bound on the stored bytes [bytes]; the least recently used entries are evicted beyond it.
    prefix : str
        namespace of the keys (the entry keys, ``<prefix>@lru`` and ``<prefix>@sizes``).
    ttl : int
        expiry of an entry [s] (a server with ``maxmemory-policy volatile-lru`` may evict them first).
    retry_after : float
        after an error, Redis is not asked again for this long [s]; calls compute meanwhile.
    """

    def __init__(self, url: str, size_limit: int = DEFAULT_SIZE_LIMIT, prefix: str = "halfcar:cache:",
                 ttl: int = 30 * 86400, retry_after: float = 5.0, timeout: float = 2.0):
        import redis

        self.url = url
        self.size_limit = int(size_limit)
        self.prefix = prefix
        self.ttl = int(ttl)
        self.retry_after = retry_after
        self._errors: tuple[type[BaseException], ...] = (redis.RedisError, OSError)
        self._client = redis.Redis.from_url(url, socket_timeout=timeout, socket_connect_timeout=timeout,
                                            health_check_interval=30)
        self._set = self._client.register_script(_SET_SCRIPT)
        self._lru, self._sizes = prefix + "@lru", prefix + "@sizes"
        self._down_until = 0.0

    def _available(self) -> bool:
        return time.monotonic() >= self._down_until

    def _failed(self, what: str, exc: BaseException) -> None:
        if self._available():
            _log.warning("shared cache %s failed (%s: %s); computing without it for %.0f s",
                         what, type(exc).__name__, exc, self.retry_after)
        self._down_until = time.monotonic() + self.retry_after

    def get(self, key: str) -> Any | None:
        """The stored value of ``key`` (touched as recently used), or None."""
        if not self._available():
            return None
        try:
            pipe = self._client.pipeline(transaction=False)
            pipe.get(self.prefix + key)
            pipe.zadd(self._lru, {self.prefix + key: time.time()}, xx=True)
            data, _ = pipe.execute()
        except self._errors as exc:
            self._failed("read", exc)
            return None
        if data is None:
            return None
        try:
            return pickle.loads(data)
        except Exception as exc:  # a corrupt or foreign entry is as good as none
            _log.warning("shared cache entry unreadable (%s)", exc)
            return None

    def set(self, key: str, value: Any) -> bool:
        """Store ``value``; False if it is larger than the whole bound or Redis failed."""
        if not self._available():
            return False
        data = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
        try:
            stored = self._set(keys=[self.prefix + key, self._lru, self._sizes],
                               args=[data, time.time(), self.size_limit, self.ttl])
        except self._errors as exc:
            self._failed("write", exc)
            return False
        return bool(stored)

    def volume(self) -> int:
        """Bytes of the entries held [bytes] (the counter the bound is enforced on)."""
        return int(self._client.hget(self._sizes, "@total") or 0)

    def __len__(self) -> int:
        return int(self._client.zcard(self._lru))

    def clear(self) -> None:
        """Remove every key under the prefix."""
        try:
            batch = []
            for name in self._client.scan_iter(match=self.prefix + "*", count=500):
                batch.append(name)
                if len(batch) >= 500:
                    self._client.delete(*batch)
                    batch = []
            if batch:
                self._client.delete(*batch)
        except self._errors as exc:
            self._failed("clear", exc)


def _locked(exc: BaseException) -> bool:
    """Whether a store call failed because another process holds the store (busy), not because it is broken.

    diskcache raises :class:`diskcache.Timeout` where it begins a transaction; a plain read or the
    opening of the store raises SQLite's own "database is locked" (or "busy").
    """
    if isinstance(exc, diskcache.Timeout):
        return True
    text = str(exc).lower()
    return isinstance(exc, sqlite3.OperationalError) and ("locked" in text or "busy" in text)


class ResultCache:
    """Memoise pure functions of validated parameters on disk, or in a shared Redis.

    Parameters
    ----------
    directory : path-like, optional
        where the cache lives; default :func:`cache_directory`.
    size_limit : int
        size bound [bytes]; the oldest stored entries are evicted beyond it (on disk; in Redis the
        least recently used).
    redis_url : str, optional
        keep the entries in this Redis instead of on disk.  Default: ``$HALFCAR_REDIS_URL`` when
        ``directory`` is the default location (so ``ResultCache(default_cache().directory)``, as a
        worker process makes its own, shares the same Redis); an explicit other directory stays on disk.
    timeout : float
        the longest wait for the on-disk store's lock [s].  A store that stays locked longer (another
        process stuck in a write, a store removed under this one) is passed by: the call computes,
        and says so in the log, rather than waiting for ever.
    """

    def __init__(self, directory: str | os.PathLike | None = None, size_limit: int = DEFAULT_SIZE_LIMIT,
                 redis_url: str | None = None, timeout: float = DISK_TIMEOUT):
        self.directory = Path(directory) if directory is not None else cache_directory()
        self.size_limit = size_limit
        self.timeout = timeout
        self._fingerprint = fingerprint()
        self._lock = threading.Lock()
        self._cache: diskcache.Cache | None = None
        if redis_url is None and self.directory == cache_directory():
            redis_url = shared_url()
        self.redis_url = redis_url
        self._redis: RedisStore | None = None
        if redis_url:
            try:
                self._redis = RedisStore(redis_url, size_limit)
            except Exception as exc:  # a malformed URL or no client: compute without a cache
                _log.warning("shared cache at %s unusable (%s); computing without a cache", redis_url, exc)

    def reopened(self) -> ResultCache:
        """A new connection to the same store under the same keys: for a background job's process.

        The job must not use this object's connection (a forked SQLite handle), nor derive its
        keys afresh: the package's source, hashed into them, may have changed on disk since this
        process started (an update in place), and the job's entries would miss this server's.
        """
        twin = ResultCache(self.directory, self.size_limit, redis_url=self.redis_url, timeout=self.timeout)
        twin._fingerprint = self._fingerprint
        return twin

    @property
    def shared(self) -> bool:
        """Whether the entries live in Redis (shared by every process that has the same URL)."""
        return self.redis_url is not None

    def _open(self) -> diskcache.Cache | None:
        if self._cache is not None and Path(self._cache.directory).exists():
            return self._cache
        with self._lock:
            try:
                self._cache = ForkSafeCache(str(self.directory), size_limit=self.size_limit,
                                            eviction_policy=EVICTION, timeout=self.timeout)
            except (sqlite3.DatabaseError, OSError) as exc:
                if _locked(exc):  # busy, not broken: leave it to the process holding it, try next call
                    _log.warning("cache at %s locked (%s); computing without it", self.directory, exc)
                    return None
                _log.warning("cache at %s unusable (%s); rebuilding it", self.directory, exc)
                shutil.rmtree(self.directory, ignore_errors=True)
                try:
                    self._cache = ForkSafeCache(str(self.directory), size_limit=self.size_limit,
                                                eviction_policy=EVICTION, timeout=self.timeout)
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
        if self.shared:
            found = self._redis.get(self.key(func, args, kwargs)) if self._redis is not None else None
            return found, found is not None
        cache = self._open()
        if cache is None:
            return None, False
        try:
            found = cache.get(self.key(func, args, kwargs), default=None)
        except Exception as exc:  # a corrupt entry, or a store locked too long, is as good as none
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
        if self.shared:
            found = self._redis.get(key) if self._redis is not None else None
            if found is not None:
                return found, True
            result = func(*args, **kwargs)
            if self._redis is not None:
                self._redis.set(key, result)
            return result, False
        cache = self._open()
        if cache is not None:
            try:
                found = cache.get(key, default=None)
            except Exception as exc:
                if _locked(exc):  # locked longer than `timeout`: compute, and leave the store be
                    _log.warning("cache at %s locked for over %g s; computing without it", self.directory,
                                 self.timeout)
                else:  # corrupt entry or database: recompute and rebuild
                    _log.warning("cache read failed (%s); rebuilding", exc)
                    self.clear(rebuild=True)
                found = None
            if found is not None:
                return found, True
        result = func(*args, **kwargs)
        cache = self._open()
        if cache is not None:
            try:
                cache.set(key, result)
            except Exception as exc:
                if _locked(exc):
                    _log.warning("cache at %s locked for over %g s; result not stored", self.directory,
                                 self.timeout)
                else:
                    _log.warning("cache write failed (%s)", exc)
        return result, False

    def clear(self, rebuild: bool = False) -> None:
        """Empty the cache (``rebuild``: remove the directory and start afresh)."""
        if self.shared:
            if self._redis is not None:
                self._redis.clear()
            return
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
    """The process-wide cache, at :func:`cache_directory` or in ``$HALFCAR_REDIS_URL`` (made on first use)."""
    global _default
    if _default is None:
        _default = ResultCache()
    return _default
