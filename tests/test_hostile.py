"""Hostile input at the raw callback endpoint: forged values never give a 500 or a traceback.

Every callback of the real app is posted to ``/_dash-update-component`` with
each input replaced by garbage (NaN, inf, strings, huge numbers, wrong
types, forged stores), through Dash's own protocol (halfcar/ui/protocol.py).
"""

import math

import pytest

from halfcar.ui.protocol import DashSession, flask_transport

HOSTILE = [math.nan, math.inf, -math.inf, "abc", "<script>alert(1)</script>", -5, 0, 1e308,
           10**400 // 10**390, None, {"x": 1}, [1, 2], True, "1e9", "../../etc/passwd",
           1e9, 1e10, -0.0, 5e-324, 2**63, "", [], {}, [None] * 1000]


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    import os

    os.environ.setdefault("HALFCAR_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
    import app

    s = DashSession(flask_transport(app.server.test_client()))
    s.load()
    return s


def _inputs(session):
    seen = []
    for dep in session.deps:
        if dep.get("clientside_function"):
            continue
        for spec in dep["inputs"] + dep.get("state", []):
            if isinstance(spec["id"], str) and not spec["id"].startswith("{"):
                seen.append((spec["id"], spec["property"]))
    return sorted(set(seen))


def test_every_input_survives_forged_values(session):
    failures = []
    for cid, prop in _inputs(session):
        for value in HOSTILE:
            for result in session.forge(cid, prop, value):
                text = str(result.body)
                if result.status not in (200, 204) or "Traceback" in text or "/work/" in text:
                    failures.append((cid, prop, value, result.status, text[:200]))
    assert not failures, failures[:5]


def test_invalid_value_is_reported_not_computed(session):
    results = session.forge("y0", "value", "abc")
    store = [r.body["response"] for r in results if r.status == 200 and "params-store" in r.body["response"]]
    assert store
    message = str(store[0].get("status-params", {}))
    assert "y0" in message


FORGED_STORES = [
    {"vehicle": {"m": 1}, "road": {}, "t_end": 5},
    {"vehicle": None, "road": None, "t_end": None, "token": "x", "error": None},
    {"vehicle": {"m": "420"}, "y01": 0.01, "y02": 0.01},
    {"y0": 1e300, "omega": -1},
    {"error": ["not", "a", "string"]},
    {"error": "x" * 100_000},
    {"vehicle": dict.fromkeys(("m", "Ix", "m1", "m2", "b1", "b2", "k", "c", "kt", "kR", "g"), 1.0),
     "road": {"y01": 0.01, "y02": 0.01, "omega": 8.0}, "t_end": 1e9},  # huge duration: refused, not run
    {"vehicle": list(range(10**6)), "road": list(range(10)), "t_end": 5.0},
]


@pytest.mark.parametrize("store", ["store-time", "store-sweep", "store-vehicle", "store-point", "store-ride"])
def test_forged_stores_show_a_message_not_a_500(session, store):
    for value in FORGED_STORES:
        for result in session.forge(store, "data", value):
            assert result.status in (200, 204), (store, str(value)[:80], str(result.body)[:300])
            text = str(result.body)
            assert "Traceback" not in text and "/work/" not in text
            if result.status == 200:
                assert "Invalid input" in text or "Waiting" in text, text[:300]


def test_huge_values_are_refused_quickly(session):
    import time

    start = time.perf_counter()
    for cid, value in (("t_end", 1e9), ("t_end", 10**6), ("thr", 1e308), ("T", [0.0] * 10**6)):
        for result in session.forge(cid, "value", value):
            # A million-element list is a 5 MB body: refusing it unread (413) is the right answer.
            assert result.status in (200, 204, 413), (cid, result.body)
            assert "Traceback" not in str(result.body)
    assert time.perf_counter() - start < 30


# --- random JSON-ish values at a random input of a random callback ------------------------------

try:
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st
except ImportError:  # pragma: no cover
    given = None

if given is not None:
    _SCALARS = (
        st.none()
        | st.booleans()
        | st.integers(min_value=-(10**30), max_value=10**30)
        | st.floats(allow_nan=True, allow_infinity=True)
        | st.sampled_from([1e308, -1e308, 5e-324, 10**18, 2**63])
        | st.text(max_size=30)
    )
    JSONISH = st.recursive(
        _SCALARS,
        lambda kids: st.lists(kids, max_size=6) | st.dictionaries(st.text(max_size=8), kids, max_size=6),
        max_leaves=25,
    )

    @settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
    @given(data=st.data())
    def test_random_values_at_random_inputs_never_give_a_500(session, data):
        deps = [d for d in session.deps if not d.get("clientside_function")]
        dep = data.draw(st.sampled_from(deps), label="callback")
        specs = [s for s in dep["inputs"] + dep.get("state", [])
                 if isinstance(s["id"], str) and not s["id"].startswith("{")]
        if not specs:
            return
        spec = data.draw(st.sampled_from(specs), label="input")
        value = data.draw(JSONISH, label="value")
        changed = f"{spec['id']}.{spec['property']}"
        result = session.post(dep, [changed], {(spec["id"], spec["property"]): value})
        text = str(result.body)
        assert result.status in (200, 204), (dep["output"], changed, value, text[:300])
        assert "Traceback" not in text and "/work/" not in text


# --- the one place that turns a store back into parameters --------------------------------------

from halfcar.ui import state  # noqa: E402


def _good(kind, query=""):
    values, _ = state.parse_query(query)
    store = state.assemble(values)
    return store if kind == "store" else state.split(store)[kind]


@pytest.mark.parametrize(
    ("kind", "forged", "match"),
    [
        ("time", None, "Waiting"),
        ("time", [1, 2], "must be an object"),
        ("time", {"vehicle": {}, "road": {}}, "exactly the keys"),
        ("time", {"error": 3}, "malformed"),
        ("sweep", {"vehicle": "x", "y01": 0.01, "y02": 0.01, "phase": 0.0}, "`vehicle` must be an object"),
        ("sweep", {"vehicle": "x", "y01": 0.01, "y02": 0.01}, "exactly the keys"),
        ("ride", {"vehicle": "x", "road": {"kind": "iso"}}, "`vehicle` must be an object"),
        ("ride", "road.kind=moon", "`road` must be an object with a `kind`"),
        ("ride", "road.speed=1e9", "`speed` must be <= 250"),
        ("ride", "road.seed=0.5", "`seed` must be an integer"),
        ("ride", "road.tracks=zigzag", "`tracks` must be one of"),
        ("ride", "road.length=1e4", "`length` must be <= 1000"),
        ("point", {"y0": math.nan, "omega": 8.0}, "`y0` must be finite"),
        ("point", {"y0": 0.01, "omega": "8"}, "`omega` must be a real number"),
        ("point", {"y0": 0.0, "omega": 8.0}, "`y0` must be > 0"),
        ("time", "t_end=1e9", "`t_end` must be <= 20"),
        ("vehicle", "m=-1", "`m` must be >= 0.001"),
    ],
)
def test_restore_refuses_forged_stores(kind, forged, match):
    if isinstance(forged, str) and forged.startswith("road."):  # a good ISO road with one value changed
        key, value = forged[5:].split("=")
        forged = _good(kind, "?road=iso")
        try:
            forged["road"][key] = float(value)
        except ValueError:
            forged["road"][key] = value
    elif isinstance(forged, str):  # a good store with one value changed
        key, value = forged.split("=")
        forged = _good(kind)
        target = forged if key in forged else forged["vehicle"]
        target[key] = float(value)
    with pytest.raises(ValueError, match=match):
        state.restore(forged, kind)


@pytest.mark.parametrize("kind", ["time", "sweep", "vehicle", "point", "ride", "store"])
@pytest.mark.parametrize("query", ["", "?road=iso&seed=7", "?road=bump&lag=1", "?road=pothole",
                                   "?speed=5&road=iso"])
def test_restore_gives_back_the_token_of_a_good_store(kind, query):
    good = _good(kind, query)
    if kind == "ride" and good.get("error"):  # a road that cannot be driven: the ride view's message only
        with pytest.raises(ValueError, match="over the dashboard's limit of 60 s"):
            state.restore(good, kind)
        return
    assert state.restore(good, kind).token == good["token"]
