"""Benchmark: server time of one state answer with and without a pinned baseline (A/B comparison).

Every view on screen (the worst case: the page shows two or three at a time), the same
parameter changes in both modes, interleaved, each mode with a fresh cache of its own; the
pinned design's results are computed into it first.  *uncached*: a k not seen before (the
current design's sweeps and runs are computed; the baseline's are read); *cached*: back to a
k seen before.  What a baseline adds is its results read (the disk cache, then memory:
``halfcar.ui.baseline.recall``), its ghost traces, and the comparison table.

Usage::

    python benchmarks/bench_compare.py [--changes 5]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from halfcar.cache import ResultCache
from halfcar.ui import callbacks, compute, ids

QUERY = "?y0=0.1&omega=20"


def answer(k: float, base, store, widgets) -> tuple[float, dict]:
    widgets[ids.K] = k
    start = time.perf_counter()
    out = callbacks.sync_state(ids.K, QUERY, widgets, store, base=base)
    callbacks.state_views(out["_values"], out["_subs"], out["_old"], None, base=out["_base"])
    return time.perf_counter() - start, (store if out["store"] is callbacks.no_update else out["store"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--changes", type=int, default=5, help="new k values per mode")
    args = parser.parse_args()
    modes = {}
    for mode in ("no baseline", "baseline pinned"):
        compute.set_cache(ResultCache(tempfile.mkdtemp()))
        first = callbacks.sync_state(None, QUERY, {}, None)
        widgets = dict(first["controls"])
        base = (callbacks.sync_state(ids.PIN, QUERY, widgets, first["store"], base=None)["baseline"]
                if mode == "baseline pinned" else None)
        _, store = answer(10000.0, base, first["store"], widgets)  # the start design (= the baseline)
        modes[mode] = {"cache": compute.get_cache(), "base": base, "store": store, "widgets": widgets,
                       "uncached": [], "cached": []}
    for i in range(args.changes):
        for m in modes.values():
            compute.set_cache(m["cache"])
            dt, m["store"] = answer(11000.0 + 1000.0 * i, m["base"], m["store"], m["widgets"])
            m["uncached"].append(dt)
            dt, m["store"] = answer(10000.0, m["base"], m["store"], m["widgets"])
            m["cached"].append(dt)
    print(f"load average {os.getloadavg()[0]:.1f}; {args.changes} changes of k per mode, "
          "every view on screen")
    for name, m in modes.items():
        print(f"{name:16s} uncached median {1e3 * statistics.median(m['uncached']):7.1f} ms   "
              f"cached median {1e3 * statistics.median(m['cached']):7.1f} ms")


if __name__ == "__main__":
    main()
