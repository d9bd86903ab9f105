"""The halfcar dashboard: ``python app.py`` serves it at http://127.0.0.1:8050.

``server = app.server`` is the WSGI application (``gunicorn app:server``).
Callbacks are registered by importing :mod:`halfcar.ui.callbacks`.
"""

from __future__ import annotations

import argparse

import dash

import halfcar.ui.callbacks  # noqa: F401  (registers the callbacks)
from halfcar.ui.layout import build_layout

app = dash.Dash(__name__, title="halfcar — wheel\u2013road separation lab", update_title=None)
app.layout = build_layout
server = app.server


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="Serve the halfcar dashboard.")
    parser.add_argument("--host", default="127.0.0.1", help="interface to listen on (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=8050, help="port (default 8050)")
    parser.add_argument("--debug", action="store_true", help="Dash debug mode (reloader, dev tools)")
    args = parser.parse_args(argv)
    app.run(host=args.host, port=args.port, debug=args.debug)


if __name__ == "__main__":
    main()
