"""The Dash dashboard (the only package that imports dash).

``ids`` holds the component ids, ``state`` the pure rules (controls, presets,
URL query, params store), ``compute`` the cached analysis calls, ``layout``
the component tree and ``callbacks`` the thin callbacks, registered with
``dash.callback`` when the module is imported (``app.py`` does).
"""
