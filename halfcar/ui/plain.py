"""Plain figures for every request the server answers: the spec plotly would send, not validated.

Building a ``go.Figure`` validates every property of the spec (~10 ms for
the time response's five planes), although the builders already write plain,
valid dicts; the dashboard's requests skip that step
(:func:`halfcar.figures.theme.plain_figures`): the browser gets the same JSON
(tests/test_plain_figures.py compares them for every view), built several
times faster.  Library users, the CLI and the tests that call a view
function directly still get a validated ``go.Figure``.
"""

from __future__ import annotations

from flask import Flask, g

from ..figures.theme import reset_plain_figures, use_plain_figures

__all__ = ["register_plain_figures"]


def register_plain_figures(server: Flask) -> None:
    """Every request to ``server`` builds plain figures (Dash runs its callbacks in a copy of the context)."""

    @server.before_request
    def _plain() -> None:
        g.halfcar_plain = use_plain_figures(True)

    @server.teardown_request
    def _restore(_exc: BaseException | None = None) -> None:
        token = g.pop("halfcar_plain", None)
        if token is not None:
            try:
                reset_plain_figures(token)
            except ValueError:  # set in another context (cannot happen with Flask's own threads)
                pass
