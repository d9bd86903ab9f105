"""A cheap health route for load balancers and the container HEALTHCHECK."""

from __future__ import annotations

import flask

from .. import __version__

__all__ = ["HEALTH_PATH", "register_health"]

HEALTH_PATH = "/healthz"


def register_health(server: flask.Flask) -> None:
    """Serve ``GET /healthz`` -> ``{"status": "ok", "version": ...}``; no computation, no paths."""

    @server.get(HEALTH_PATH)
    def healthz():
        return flask.jsonify(status="ok", version=__version__)
