"""The halfcar dashboard: ``python app.py`` serves it at http://127.0.0.1:8050.

``server = app.server`` is the WSGI application (``gunicorn app:server``,
settings in gunicorn.conf.py).  Callbacks are registered by importing
:mod:`halfcar.ui.callbacks` (the state callback and, through the view
registry, every view's own) and :mod:`halfcar.ui.studies`.  Background jobs
run through Dash's DiskcacheManager, or through its CeleryManager when
``HALFCAR_REDIS_URL`` is set; ``celery_app`` is then the Celery application
for the workers::

    celery -A app:celery_app worker --concurrency 2
"""

from __future__ import annotations

import os

# BLAS on one thread in the server, its workers and its jobs, set before numpy loads it: the dashboard's
# matrices are 8 x 8, and the threads of a threaded OpenBLAS take CPU time that other requests need
# (measured with benchmarks/bench_server.py: the frequency view's answer 27 -> 14 ms median, its CPU
# time 48 -> 14 ms; limiting the threads after loading, with threadpoolctl, did not do it).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse

import dash

import halfcar.ui.callbacks  # (registers the state and view callbacks)
import halfcar.ui.studies  # noqa: F401  (registers the design-study callbacks)
from halfcar.ui.background import make_manager
from halfcar.ui.guard import register_guard
from halfcar.ui.health import register_health
from halfcar.ui.layout import build_layout
from halfcar.ui.plain import register_plain_figures
from halfcar.ui.warm import warm_page

background_manager, celery_app = make_manager()
app = dash.Dash(__name__, title="halfcar — wheel\u2013road separation lab", update_title=None,
                background_callback_manager=background_manager)
app.layout = build_layout
server = app.server
register_health(server)
register_guard(app)  # forged or unknown requests at Dash's routes: 4xx, not 500
register_plain_figures(server)  # figures as plain specs, without plotly's validation


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="Serve the halfcar dashboard.")
    parser.add_argument("--host", default="127.0.0.1", help="interface to listen on (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=8050, help="port (default 8050)")
    parser.add_argument("--debug", action="store_true", help="Dash debug mode (reloader, dev tools)")
    parser.add_argument("--no-warm", dest="warm", action="store_false",
                        help="listen at once, without opening the first page inside the server first")
    args = parser.parse_args(argv)
    if args.warm:
        try:
            print(f"halfcar: first page warmed in {warm_page(server):.1f} s", flush=True)
        except Exception as exc:  # a page that fails here fails for visitors too: serve, and say so
            print(f"halfcar: warming the first page failed ({exc}); serving anyway", flush=True)
    app.run(host=args.host, port=args.port, debug=args.debug)


if __name__ == "__main__":
    main()
