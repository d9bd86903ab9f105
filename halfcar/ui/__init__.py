"""The Dash dashboard (the only package that imports dash).

``ids`` holds the component ids (``ids.VIEWS`` is the registry of the
views), ``state`` the pure rules (controls, presets, URL query, params
store), ``compute`` the cached analysis calls, ``views`` one module per view
(its card, its callbacks, its CSV export), ``studies`` the design-studies
panel, ``layout`` the component tree and ``callbacks`` the state callback
and the page-wide ones.  Callbacks are registered with ``dash.callback``
when their modules are imported (``app.py`` imports ``callbacks``, which
imports the views, and ``studies``).
"""
