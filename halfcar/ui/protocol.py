"""A small client of Dash's own HTTP protocol, standing in for the browser's renderer.

It reads ``/_dash-layout`` and ``/_dash-dependencies``, keeps every
component property, and when a property changes it posts each dependent
callback to ``/_dash-update-component`` exactly as the renderer does (flat
inputs and states with values, ``changedPropIds``), applies the outputs
and follows the chain.  Used to warm a server's first page before it
listens (:func:`halfcar.ui.warm.warm_page`), by the hostile-input tests
(forged values) and by ``benchmarks/load.py`` (many users at once, no
browser per user).  Standard library only.

The transport is pluggable: a Flask test client or an HTTP base URL.
"""

from __future__ import annotations

import json
import time
import urllib.error
import urllib.request
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

Transport = Callable[[str, str, Any], tuple[int, Any]]


def flask_transport(client) -> Transport:
    """Requests through a Flask test client."""

    def send(method: str, path: str, body: Any = None) -> tuple[int, Any]:
        resp = client.get(path) if method == "GET" else client.post(path, json=body)
        text = resp.get_data(as_text=True)
        try:
            return resp.status_code, json.loads(text) if text else None
        except json.JSONDecodeError:
            return resp.status_code, text

    return send


def http_transport(base: str, timeout: float = 60.0) -> Transport:
    """Requests over HTTP to a running server at ``base``."""

    def send(method: str, path: str, body: Any = None) -> tuple[int, Any]:
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(base + path, data=data, method=method,
                                     headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=timeout) as resp:
                status, text = resp.status, resp.read().decode()
        except urllib.error.HTTPError as err:
            status, text = err.code, err.read().decode()
        try:
            return status, json.loads(text) if text else None
        except json.JSONDecodeError:
            return status, text

    return send


def _key(component_id: Any) -> str:
    return json.dumps(component_id, sort_keys=True) if isinstance(component_id, dict) else str(component_id)


def _input_key(spec: dict) -> str:
    cid = spec["id"]
    return _key(_parse_id(cid) if isinstance(cid, str) else cid)


def _parse_id(text: str) -> Any:
    return json.loads(text) if text.startswith("{") else text


def _split_outputs(spec: str) -> list[tuple[Any, str]]:
    """'..a.b...c.d..' or 'a.b' -> [(id, prop), ...]; ids may be JSON (pattern-matching)."""
    parts = spec[2:-2].split("...") if spec.startswith("..") else [spec]
    out = []
    for part in parts:
        cid, _, prop = part.rpartition(".")
        out.append((_parse_id(cid), prop))
    return out


def _matches(pattern: dict, cid: Any) -> bool:
    if not isinstance(cid, dict) or set(cid) != set(pattern):
        return False
    return all(v == ["ALL"] or v == "ALL" or cid[k] == v for k, v in pattern.items())


@dataclass
class CallResult:
    status: int
    seconds: float
    body: Any


@dataclass
class DashSession:
    """One simulated browser tab."""

    send: Transport
    props: dict[tuple[str, str], Any] = field(default_factory=dict)
    ids: dict[str, Any] = field(default_factory=dict)
    deps: list[dict] = field(default_factory=list)
    calls: list[CallResult] = field(default_factory=list)
    posted: list[dict] = field(default_factory=list)  # the callback of each call, in order

    def load(self) -> None:
        """Fetch layout and dependencies, then run the initial callbacks like a page load."""
        status, layout = self.send("GET", "/_dash-layout", None)
        assert status == 200, status
        self._collect(layout)
        status, self.deps = self.send("GET", "/_dash-dependencies", None)
        assert status == 200, status
        initial = [d for d in self.deps
                   if not d.get("prevent_initial_call") and not d.get("clientside_function")]
        self._run(initial, changed=[])

    def _collect(self, node: Any) -> None:
        if isinstance(node, list):
            for child in node:
                self._collect(child)
            return
        if not isinstance(node, dict) or "props" not in node:
            return
        props = node["props"]
        if "id" in props:
            key = _key(props["id"])
            self.ids[key] = props["id"]
            for prop, value in props.items():
                if prop != "id":
                    self.props[(key, prop)] = value
        for value in props.values():
            if isinstance(value, (dict, list)):
                self._collect(value)

    def _expand(self, cid: Any) -> list[Any]:
        if isinstance(cid, dict) and any(v in (["ALL"], "ALL") for v in cid.values()):
            return [real for real in self.ids.values() if _matches(cid, real)]
        return [cid]

    def _values(self, specs: list[dict]) -> list:
        out = []
        for spec in specs:
            cid = spec["id"]
            pattern = _parse_id(cid) if isinstance(cid, str) and cid.startswith("{") else cid
            matched = self._expand(pattern)
            prop = spec["property"]
            items = [{"id": m, "property": prop, "value": self.props.get((_key(m), prop))} for m in matched]
            if isinstance(pattern, dict) and any(v in (["ALL"], "ALL") for v in pattern.values()):
                out.append(items)
            else:
                out.append(items[0])
        return out

    def post(self, dep: dict, changed: list[str], overrides: dict | None = None) -> CallResult:
        """Post one callback; ``overrides`` forges input values: {(id, prop): value}."""
        outputs_spec = _split_outputs(dep["output"])
        outputs = []
        for cid, prop in outputs_spec:
            matched = self._expand(cid)
            if isinstance(cid, dict) and matched != [cid]:
                outputs.append([{"id": m, "property": prop} for m in matched])
            else:
                outputs.append({"id": cid, "property": prop})
        inputs = self._values(dep["inputs"])
        state = self._values(dep.get("state", []))
        for item in inputs + state:
            if isinstance(item, dict) and overrides:
                item["value"] = overrides.get((_key(item["id"]), item["property"]), item["value"])
        body = {
            "output": dep["output"],
            "outputs": outputs if len(outputs) > 1 or dep["output"].startswith("..") else outputs[0],
            "inputs": inputs,
            "state": state,
            "changedPropIds": changed,
        }
        start = time.perf_counter()
        status, payload = self.send("POST", "/_dash-update-component", body)
        result = CallResult(status, time.perf_counter() - start, payload)
        self.calls.append(result)
        self.posted.append(dep)
        return result

    def _apply(self, payload: Any) -> list[str]:
        changed = []
        if isinstance(payload, dict) and isinstance(payload.get("response"), dict):
            for key, props in payload["response"].items():
                for prop, value in props.items():
                    if self.props.get((key, prop)) != value:
                        self.props[(key, prop)] = value
                        changed.append(f"{key}.{prop}")
        return changed

    def _triggered_by(self, props: Any) -> list[dict]:
        """The server callbacks with an input among ``props`` (``"id.prop"`` strings)."""
        return [d for d in self.deps if not d.get("clientside_function")
                and any(f"{_input_key(i)}.{i['property']}" in props for i in d["inputs"])]

    def _run(self, deps: list[dict], changed: list[str], overrides: dict | None = None) -> None:
        """Post ``deps``, apply their outputs and follow the chain in waves, as the renderer does.

        Like dash-renderer, a callback is not run again by a chain it started
        (its own outputs, or those of callbacks it triggered, coming back as its
        inputs: the renderer prunes such "circular" requests).
        """
        wave = [(dep, frozenset()) for dep in deps]
        changed_now = list(changed)
        for _ in range(12):  # a bounded number of waves, like a settled page
            produced: dict[str, frozenset] = {}
            for dep, before in wave:
                result = self.post(dep, changed_now, overrides)
                if result.status == 200:
                    chain = before | {dep["output"]}
                    for prop in self._apply(result.body):
                        produced[prop] = produced.get(prop, frozenset()) | chain
            overrides = None
            if not produced:
                return
            wave = []
            for dep in self._triggered_by(produced):
                keys = (f"{_input_key(i)}.{i['property']}" for i in dep["inputs"])
                before = frozenset().union(*(produced[k] for k in keys if k in produced))
                if dep["output"] not in before:
                    wave.append((dep, before))
            changed_now = list(produced)

    def set(self, component_id: str, prop: str, value: Any) -> list[CallResult]:
        """Change one property as a user would, and run every callback that follows."""
        before = len(self.calls)
        key = _key(component_id)
        self.props[(key, prop)] = value
        changed = [f"{key}.{prop}"]
        wave = [d for d in self.deps if not d.get("clientside_function")
                and any(i["id"] == component_id and i["property"] == prop for i in d["inputs"])]
        self._run(wave, changed)
        return self.calls[before:]

    def forge(self, component_id: str, prop: str, value: Any) -> list[CallResult]:
        """Post the callbacks of ``component_id.prop`` with a forged value, bypassing any widget limits."""
        key = _key(component_id)
        deps = [d for d in self.deps if not d.get("clientside_function")
                and any(i["id"] == component_id and i["property"] == prop for i in d["inputs"])]
        return [self.post(d, [f"{key}.{prop}"], {(key, prop): value}) for d in deps]
