"""A small client of Dash's own HTTP protocol, standing in for the browser's renderer.

It reads ``/_dash-layout`` and ``/_dash-dependencies``, keeps every
component property, and when a property changes it posts each dependent
callback to ``/_dash-update-component`` exactly as the renderer does (flat
inputs and states with values, ``changedPropIds``), applies the outputs
and follows the chain.  Background callbacks are followed as the renderer
does: the answer that starts a job carries its handles, :meth:`DashSession.poll`
asks for the result, and a new start of the same callback names the job it
replaces (``oldJob``, which the server ends).  Used to warm a server's first
page before it listens (:func:`halfcar.ui.warm.warm_page`), by the
hostile-input tests (forged values) and by ``benchmarks/load.py`` (many users
at once, no browser per user).  Standard library only.

The transport is pluggable: a Flask test client or an HTTP base URL.
"""

from __future__ import annotations

import json
import re
import time
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from . import ids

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
class Job:
    """A background callback's job that the server runs for this tab, with the handles it signed."""

    dep: dict
    cache_key: str
    job: str
    started: float
    #: When its answer came (``perf_counter``), and whether it was replaced by a newer start instead.
    done: float | None = None
    replaced: bool = False


_CONFIG = re.compile(r'<script id="_dash-config" type="application/json">(.*?)</script>', re.S)


@dataclass
class DashSession:
    """One simulated browser tab."""

    send: Transport
    props: dict[tuple[str, str], Any] = field(default_factory=dict)
    ids: dict[str, Any] = field(default_factory=dict)
    deps: list[dict] = field(default_factory=list)
    calls: list[CallResult] = field(default_factory=list)
    posted: list[dict] = field(default_factory=list)  # the callback of each call, in order
    #: The running background jobs, by the output spec of their callback; and every job, in order.
    jobs: dict[str, Job] = field(default_factory=dict)
    history: list[Job] = field(default_factory=list)
    #: The page's signed token, echoed on every callback request (background handles are bound to it).
    end_id: str | None = None
    #: How many reports of the views on screen the page has made (:meth:`show`).
    reports: int = 0

    def load(self) -> None:
        """Fetch the page's config, layout and dependencies, then run the initial callbacks (a page load)."""
        status, page = self.send("GET", "/", None)
        found = _CONFIG.search(page) if status == 200 and isinstance(page, str) else None
        if found:
            self.end_id = json.loads(found.group(1)).get("end_id")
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

    def post(self, dep: dict, changed: list[str], overrides: dict | None = None,
             handles: Job | None = None) -> CallResult:
        """Post one callback; ``overrides`` forges input values: {(id, prop): value}.

        A background callback's post starts a job (naming the one it replaces);
        with ``handles`` it asks for that job's result instead.
        """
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
        args = {"endId": self.end_id} if self.end_id else {}
        old = self.jobs.get(dep["output"]) if dep.get("background") else None
        if handles is not None:
            args.update(cacheKey=handles.cache_key, job=handles.job)
        elif old is not None:
            args["oldJob"] = old.job
        path = "/_dash-update-component" + (f"?{urllib.parse.urlencode(args)}" if args else "")
        start = time.perf_counter()
        status, payload = self.send("POST", path, body)
        result = CallResult(status, time.perf_counter() - start, payload)
        self.calls.append(result)
        self.posted.append(dep)
        if handles is None and old is not None:
            old.replaced = True
            del self.jobs[dep["output"]]
        if handles is None and status == 200 and isinstance(payload, dict) and "job" in payload:
            job = Job(dep, payload["cacheKey"], payload["job"], start)
            self.jobs[dep["output"]] = job
            self.history.append(job)
        return result

    def poll(self) -> list[CallResult]:
        """Ask once for each running job's result; apply those that came, and run what follows them."""
        results = []
        for output, job in list(self.jobs.items()):
            result = self.post(job.dep, [], handles=job)
            results.append(result)
            if result.status == 200 and isinstance(result.body, dict) and "response" not in result.body:
                progress: dict[str, dict] = {}
                for spec, value in (result.body.get("progress") or {}).items():
                    cid, _, prop = spec.rpartition(".")
                    progress.setdefault(cid, {})[prop] = value
                self._apply({"response": progress})
                continue  # still running
            job.done = time.perf_counter()
            if self.jobs.get(output) is job:
                del self.jobs[output]
            if result.status == 200:
                self._follow(self._apply(result.body))
        return results

    def wait(self, timeout: float = 60.0, interval: float = 0.1) -> bool:
        """Poll every ``interval`` s until no job runs (True) or ``timeout`` s have passed (False)."""
        deadline = time.perf_counter() + timeout
        while self.jobs:
            self.poll()
            if not self.jobs:
                break
            if time.perf_counter() >= deadline:
                return False
            time.sleep(interval)
        return True

    def _follow(self, changed: list[str]) -> None:
        """Run the server callbacks that ``changed`` properties trigger, and their chain."""
        if changed:
            self._run(self._triggered_by(set(changed)), changed)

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

    def show(self, views: list[str] | tuple[str, ...]) -> list[CallResult]:
        """Put ``views`` on screen as assets/visibility.js reports them: stale, so drawn now (a page
        load draws only its first screen), then, once drawn, settled (up to date)."""
        self.reports += 1
        report = {"visible": list(views), "stale": list(views), "n": self.reports}
        calls = self.set(ids.VISIBLE, "data", report)
        self.props[(ids.SETTLED, "data")] = {"n": self.reports}
        return calls

    def forge(self, component_id: str, prop: str, value: Any) -> list[CallResult]:
        """Post the callbacks of ``component_id.prop`` with a forged value, bypassing any widget limits."""
        key = _key(component_id)
        deps = [d for d in self.deps if not d.get("clientside_function")
                and any(i["id"] == component_id and i["property"] == prop for i in d["inputs"])]
        return [self.post(d, [f"{key}.{prop}"], {(key, prop): value}) for d in deps]
