"""Forged or unknown requests at Dash's routes get a 4xx, never a 500 or an ERROR in the log.

Dash trusts the shape of what its renderer posts to
``/_dash-update-component``: a body that names a callback the server does
not have (a clientside one, a made-up id), that is not a JSON object, or
whose ``inputs``/``state``/``outputs`` lists do not fit the callback ends in
a ``KeyError``/``TypeError`` inside Dash -- a 500 with a traceback at ERROR
in the server log.  :func:`register_guard` checks the shape before Dash sees
the body (a ``before_request`` hook) and answers a misfit with a small JSON
4xx: ``400`` for a malformed body, ``404`` for a callback that does not
exist server-side.  The *values* are not judged here: every callback
validates its own inputs and answers bad ones with a message (200).

It also maps Dash's ``DependencyException`` (an unknown package or file
under ``/_dash-component-suites/``) to 404.  Rejections are logged at INFO
on the ``halfcar.guard`` logger.
"""

from __future__ import annotations

import gzip
import json
import logging
import zlib
from typing import Any

import dash
import flask
from dash.exceptions import DependencyException, InvalidCallbackReturnValue

__all__ = ["check_update_body", "register_guard"]

_log = logging.getLogger("halfcar.guard")

#: Largest request body accepted at the callback route [bytes] (the page's own are a few kB).
MAX_BODY = 4 * 2**20


class Rejected(Exception):
    """A request that does not fit: ``status`` (4xx) and a one-line reason."""

    def __init__(self, status: int, reason: str) -> None:
        super().__init__(reason)
        self.status = status
        self.reason = reason


def _pattern_wants_list(spec_id: Any) -> bool:
    """A pattern id with ALL or ALLSMALLER: the renderer sends a list of items for it."""
    try:
        pattern = json.loads(spec_id) if isinstance(spec_id, str) else spec_id
    except ValueError:
        return False
    return isinstance(pattern, dict) and any(v in (["ALL"], ["ALLSMALLER"]) for v in pattern.values())


def _check_item(item: Any, where: str) -> None:
    if not isinstance(item, dict):
        raise Rejected(400, f"{where} must be an object with id and property")
    if not isinstance(item.get("id"), str | dict) or not isinstance(item.get("property"), str):
        raise Rejected(400, f"{where} needs a string or object `id` and a string `property`")


def _check_slots(given: Any, specs: list[dict], name: str) -> None:
    if not isinstance(given, list):
        raise Rejected(400, f"`{name}` must be a list")
    if len(given) != len(specs):
        raise Rejected(400, f"`{name}` has {len(given)} entries, the callback takes {len(specs)}")
    for i, (item, spec) in enumerate(zip(given, specs, strict=True)):
        where = f"`{name}[{i}]`"
        if _pattern_wants_list(spec.get("id")):
            if not isinstance(item, list):
                raise Rejected(400, f"{where} must be a list (a pattern-matching ALL input)")
            if len(item) > 10_000:
                raise Rejected(400, f"{where} has too many entries")
            for j, sub in enumerate(item):
                _check_item(sub, f"{where}[{j}]")
        else:
            _check_item(item, where)


def _output_ids(output: str) -> list[str]:
    """The component ids in a callback's output key ``..a.x...b.y..`` (or ``a.x``; ``@hash`` suffixes)."""
    parts = output[2:-2].split("...") if output.startswith("..") and output.endswith("..") else [output]
    return [part.rpartition(".")[0] for part in parts]


def check_update_body(body: Any, callbacks: dict[str, dict]) -> None:
    """Raise :class:`Rejected` unless ``body`` is a well-formed call of a server-side callback."""
    if not isinstance(body, dict):
        raise Rejected(400, "the body must be a JSON object")
    if "streamDownlink" in body or "streamCancel" in body:
        if not any(cb.get("stream") for cb in callbacks.values()):
            raise Rejected(400, "this app has no streaming callbacks")
        return  # Dash's own streaming protocol
    output = body.get("output")
    if not isinstance(output, str):
        raise Rejected(400, "`output` must be a string naming a callback")
    cb = callbacks.get(output)
    if cb is None or not callable(cb.get("callback")):
        raise Rejected(404, "no server-side callback has that output")
    _check_slots(body.get("inputs"), cb.get("inputs", []), "inputs")
    if "state" in body or cb.get("state"):
        _check_slots(body.get("state"), cb.get("state", []), "state")
    outputs = body.get("outputs")
    if cb.get("no_output"):
        return
    specs = _output_ids(output)
    if output.startswith(".."):
        if not isinstance(outputs, list) or len(outputs) != len(specs):
            raise Rejected(400, f"`outputs` must be a list of {len(specs)} outputs")
        entries = outputs
    else:
        entries = [outputs]
    for i, (entry, spec_id) in enumerate(zip(entries, specs, strict=True)):
        where = f"`outputs[{i}]`" if output.startswith("..") else "`outputs`"
        if _pattern_wants_list(spec_id):
            if not isinstance(entry, list) or len(entry) > 10_000:
                raise Rejected(400, f"{where} must be a list (a pattern-matching ALL output)")
            for j, item in enumerate(entry):
                _check_item(item, f"{where}[{j}]")
        else:
            _check_item(entry, where)
    changed = body.get("changedPropIds", [])
    if not isinstance(changed, list) or not all(isinstance(c, str) for c in changed):
        raise Rejected(400, "`changedPropIds` must be a list of strings")


def _read_json(request: flask.Request) -> Any:
    length = request.content_length
    if length is not None and length > MAX_BODY:
        raise Rejected(413, "request body too large")
    data = request.get_data(cache=True)
    if len(data) > MAX_BODY:
        raise Rejected(413, "request body too large")
    if "gzip" in request.headers.get("Content-Encoding", ""):
        try:
            data = gzip.decompress(data)
        except (OSError, EOFError, zlib.error):
            raise Rejected(400, "the body is not valid gzip") from None
        if len(data) > 8 * MAX_BODY:
            raise Rejected(413, "request body too large")
    elif not (request.mimetype or "").endswith("json"):
        raise Rejected(415, "the body must be application/json")
    try:
        return json.loads(data)
    except (ValueError, RecursionError):
        raise Rejected(400, "the body is not valid JSON") from None


def register_guard(app: dash.Dash) -> None:
    """Check every request to ``app``'s callback route before Dash runs it; 404 for unknown assets."""
    server = app.server
    update_path = app.config.routes_pathname_prefix + "_dash-update-component"

    def callbacks() -> dict[str, dict]:
        from dash import _callback

        return {**_callback.GLOBAL_CALLBACK_MAP, **app.callback_map}

    def reject(status: int, reason: str) -> flask.Response:
        _log.info("rejected %s %s with %d: %s", flask.request.method, flask.request.path, status, reason)
        response = flask.jsonify(error=reason)
        response.status_code = status
        return response

    @server.before_request
    def _guard_update() -> flask.Response | None:
        request = flask.request
        if request.path != update_path or request.method != "POST":
            return None
        try:
            check_update_body(_read_json(request), callbacks())
        except Rejected as exc:
            return reject(exc.status, exc.reason)
        return None

    @server.errorhandler(InvalidCallbackReturnValue)
    def _misfit_outputs(exc: InvalidCallbackReturnValue) -> flask.Response:
        # The renderer lists the pattern-matching outputs it has on the page; a list that does not
        # fit the callback's answer is forged (a real misfit would fail every browser test too).
        _log.warning("callback answer does not fit the posted outputs: %s", str(exc).splitlines()[0])
        return reject(400, "`outputs` do not fit the callback")

    @server.errorhandler(DependencyException)
    def _unknown_dependency(exc: DependencyException) -> flask.Response:
        return reject(404, "no such component file")
