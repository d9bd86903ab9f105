"""The dashboard's views, one module each, and the registry that puts them on the page.

The registry is :data:`halfcar.ui.ids.VIEWS`: each key ``k`` there is the
module ``halfcar/ui/views/k.py`` here, whose ``VIEW`` (a :class:`~.base.View`)
gives the view's card, the sub-stores it shows and its part of the state
callback's answer; its callbacks are registered when it is imported.  From
:data:`VIEWS` the layout builds the cards, the presentation-mode selector and
the status line, and the state callback its outputs (:data:`STATE_OUTPUTS`)
and the tokens the page waits for (:func:`view_tokens`).

Adding a view: its figure builder in ``halfcar/figures/``, its module here,
its test file, and its key in ``ids.VIEWS``.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

from .. import ids
from .base import Change, View

__all__ = ["STATE_OUTPUTS", "VIEWS", "Change", "View", "figure_ids", "first_screen", "view_tokens"]


def _load(key: str) -> View:
    """The ``VIEW`` of the module of view ``key`` (importing it registers its callbacks)."""
    view = import_module(f"{__name__}.{key}").VIEW
    if view.key != key:
        raise ValueError(f"the module of view `{key}` declares the view `{view.key}`")
    return view


#: The registered views, in display order.
VIEWS: tuple[View, ...] = tuple(_load(key) for key in ids.VIEWS)
#: Every output the views write in the state callback's answer: name -> (component id, property).
STATE_OUTPUTS: dict[str, tuple[str, str]] = {name: out for v in VIEWS for name, out in v.outputs.items()}


def first_screen(chosen: Any = None, present: bool = False) -> frozenset[str]:
    """The views a page shows before it has measured what is on its screen.

    The view ``chosen`` for presentation mode or named by a ``view=`` link,
    with its companion (the page opens on it), and, unless in presentation
    mode (``present``: one view at a time), the first row of cards (the first
    view and its companion).  Drawing only these at a page load lets the
    browser paint the first view without first drawing every figure of the
    page; the others are drawn as they come into view.
    """
    by_key = {v.key: v for v in VIEWS}
    keys = set() if present and chosen in by_key else {VIEWS[0].key, VIEWS[0].companion}
    if chosen in by_key:
        keys |= {chosen, by_key[chosen].companion}
    return frozenset(k for k in keys if k in by_key)


def view_tokens(subs: dict[str, dict[str, Any]], theme: str = "n", base: str | None = None) -> dict[str, str]:
    """The token each view's figure carries (``layout.meta.token``) once it shows ``subs`` in ``theme``
    (and the pinned baseline of token ``base``, if any)."""
    return {v.key: v.token(subs, theme, base) for v in VIEWS}


def figure_ids() -> dict[str, str]:
    """The id of each view's graph, by view key (for assets/visibility.js)."""
    return {v.key: v.figure_id for v in VIEWS}
