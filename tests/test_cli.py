"""`python -m halfcar` as a user runs it: real subprocesses, real output."""

import csv
import dataclasses
import io
import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from halfcar import TABLE1, VehicleParams


def run(*args):
    cmd = [sys.executable, "-m", "halfcar", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def table_rows(text):
    """The CSV's rows after its ``#`` header lines."""
    return list(csv.reader(line for line in io.StringIO(text) if not line.startswith("#")))


def parse_csv(text):
    rows = table_rows(text)
    return rows[0], np.array(rows[1:], dtype=float)


SIM_COLUMNS = "t,x,phi,x1,x2,x_dot,phi_dot,x1_dot,x2_dot,xr1,xr2,I1,I2".split(",")
SWEEP_COLUMNS = ("omega,x_linear,phi_linear,x1_linear,x2_linear,x_separation,phi_separation,"
                 "x1_separation,x2_separation,airborne1,airborne2").split(",")


def test_simulate_csv():
    proc = run("simulate", "--y0", "0.1", "--omega", "20", "--t-end", "2", "--samples", "201")
    assert proc.returncode == 0, proc.stderr
    header, data = parse_csv(proc.stdout)
    assert header == SIM_COLUMNS
    assert data.shape == (201, 13)
    np.testing.assert_allclose(data[:, 0], np.linspace(0, 2, 201), atol=1e-12)
    np.testing.assert_allclose(data[:, 9], 0.1 * np.sin(20 * data[:, 0]), atol=1e-15)
    assert set(data[:, 11]) == {0.0, 0.05} and set(data[:, 12]) == {0.0, -0.05}


def test_simulate_json_with_geometry_ratio():
    proc = run("simulate", "--p", "0.35", "--b", "1.5", "--y01", "0.01", "--y02", "0.02",
               "--samples", "11", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert len(doc["t"]) == 11 and doc["units"]["phi"] == "rad"
    assert doc["events"] == [] and doc["n_steps"] > 0


def test_sweep_csv_and_json():
    proc = run("sweep", "--y0", "0.1", "--omega-min", "5", "--omega-max", "50", "--points", "10")
    assert proc.returncode == 0, proc.stderr
    header, data = parse_csv(proc.stdout)
    assert header == SWEEP_COLUMNS and data.shape == (10, 11)
    np.testing.assert_allclose(data[:, 0], np.linspace(5, 50, 10))
    assert np.all((data[:, 9:] >= 0) & (data[:, 9:] <= 1))
    proc = run("sweep", "--y01", "0.05", "--y02", "0.08", "--points", "5", "--format", "json")
    doc = json.loads(proc.stdout)
    assert proc.returncode == 0 and 0 < doc["compute_seconds"] < 60
    assert all(len(doc[c]) == 5 for c in SWEEP_COLUMNS)


def test_onset_and_speed():
    proc = run("onset", "--points", "5", "--omega-min", "10", "--omega-max", "90")
    header, data = parse_csv(proc.stdout)
    assert proc.returncode == 0 and header[:3] == ["omega", "y0_onset", "first_wheel"]
    assert np.all(data[:, 1] > 0) and set(data[:, 2]) <= {1.0, 2.0}
    proc = run("speed", "--omega", "6", "--wavelength", "8")
    header, data = parse_csv(proc.stdout)
    assert header == ["wavelength", "speed_kmh"]
    assert data[0, 1] == pytest.approx(3.6 * 8 * 6 / (2 * math.pi))
    header, data = parse_csv(run("speed", "--omega", "60").stdout)
    assert data[:, 0].tolist() == [1, 2, 4, 6, 8, 16, 20]


@pytest.mark.parametrize(("args", "name"), [
    (["simulate", "--m", "-420"], "m"),
    (["simulate", "--p", "1.2"], "p"),
    (["simulate", "--p", "0"], "p"),
    (["simulate", "--kt", "nan"], "kt"),
    (["simulate", "--k", "inf"], "k"),
    (["simulate", "--omega", "0"], "omega"),
    (["simulate", "--omega", "-3"], "omega"),
    (["simulate", "--t-end", "10000", "--omega", "10000"], "--t-end"),
    (["simulate", "--samples", "1"], "samples"),
    (["simulate", "--m", "heavy"], "--m"),
    (["simulate", "--p", "0.4", "--b1", "0.6"], "b1"),
    (["sweep", "--points", "0"], "points"),
    (["sweep", "--omega-min", "50", "--omega-max", "10"], "--omega-max"),
    (["sweep", "--y0", "-0.1"], "y0"),
    (["sweep", "--y0", "0.1", "--y02", "0.2"], "y0"),
    (["onset", "--points", "1"], "points"),
    (["speed", "--omega", "nan"], "omega"),
])
def test_bad_input_exit_2_one_line(args, name):
    proc = run(*args)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert name in lines[0] and "Traceback" not in proc.stderr
    assert proc.stdout == ""


def test_help_and_version():
    assert run("--help").returncode == 0
    proc = run("--version")
    assert proc.returncode == 0 and "halfcar" in proc.stdout


def test_bare_invocation_prints_usage_and_exits_2():
    proc = run()
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.startswith("usage: python -m halfcar ")
    for command in ("simulate", "sweep", "onset", "speed", "warmup"):
        assert command in proc.stderr
    assert "Traceback" not in proc.stderr


@pytest.mark.parametrize(("args", "flag"), [
    (["simulate", "--t-end", "-1"], "`--t-end`"),
    (["simulate", "--samples", "1"], "`--samples`"),
    (["sweep", "--t-min", "0"], "`--t-min`"),
    (["sweep", "--omega-min", "0"], "`--omega-min`"),
    (["periodic", "--omega", "20", "--max-period", "0"], "`--max-period`"),
    (["ride", "--class", "Q", "--speed", "50"], "`--class`"),
    (["ride", "--road", "bump", "--speed", "50", "--event-length", "-1"], "`--event-length`"),
    (["ride", "--class", "C", "--speed", "50", "--length", "-1"], "`--length`"),
])
def test_errors_name_the_flag_typed(args, flag):
    proc = run(*args)
    assert proc.returncode == 2
    line = proc.stderr.strip()
    assert line.startswith(f"python -m halfcar {args[0]}: error: ") and flag in line, line
    assert "_" not in line.split("error:")[1].split(",")[0]  # `t_end` never appears, only `--t-end`


def test_help_shows_the_table_1_defaults():
    text = run("simulate", "--help").stdout
    assert text.startswith("usage: python -m halfcar simulate")
    flat = " ".join(text.split())
    for name in ("m", "Ix", "m1", "m2", "k", "c", "kt", "kR", "b1", "b2"):
        assert f"--{name} X " in flat and f"(default {getattr(TABLE1, name):g})" in flat, name
    for shown in ("--t-end S duration [s] (default 5)", "(default 2001)", "(default rest)", "(default csv)",
                  "(default 8.0)"):
        assert shown in flat, shown
    flat = " ".join(run("sweep", "--help").stdout.split())
    for shown in ("(default 400)", "(default 1)", "(default 100)", "(default window)", "(default 6)"):
        assert shown in flat, shown


def test_simulate_help_explains_every_column():
    text = run("simulate", "--help").stdout
    rows = {line.split()[0]: line for line in text.splitlines() if line.startswith("  ") and "[" in line
            and line.split()[0] in SIM_COLUMNS}
    assert list(rows) == SIM_COLUMNS
    for name, unit in (("t", "[s]"), ("x", "[m]"), ("phi", "[rad]"), ("x1_dot", "[m/s]"),
                       ("phi_dot", "[rad/s]"), ("xr2", "[m]"), ("I1", "[-]"), ("I2", "[-]")):
        assert unit in rows[name], rows[name]
    assert "0.05" in rows["I1"] and "-0.05" in rows["I2"] and "off" in rows["I1"]


def test_warmup_says_what_it_does():
    proc = run("warmup")
    assert proc.returncode == 0, proc.stderr
    assert "compiling the solver kernels" in proc.stderr and proc.stdout.startswith("kernels ready in ")
    quiet = run("warmup", "--quiet")
    assert quiet.returncode == 0 and quiet.stderr == "" and quiet.stdout.startswith("kernels ready in ")


def test_defaults_are_table_1():
    """No vehicle flags means Table 1: the CLI's numbers are the API's for TABLE1."""
    from halfcar import Road, simulate

    proc = run("simulate", "--y0", "0.05", "--omega", "12", "--t-end", "1", "--samples", "6")
    _, data = parse_csv(proc.stdout)
    api = simulate(TABLE1, Road.equal(0.05, 12.0), 1.0, 6)
    np.testing.assert_array_equal(data[:, 1:5], api.q)  # repr() round-trips floats exactly


def test_periodic_json_is_the_orbit():
    proc = run("periodic", "--omega", "45", "--y0", "0.1")
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc["period"] == 2 and doc["stable"] is True
    assert len(doc["state"]) == 8 and len(doc["multipliers"]) == 8
    assert all(len(m) == 2 for m in doc["multipliers"])
    assert max(math.hypot(*m) for m in doc["multipliers"]) < 1
    assert set(doc["amplitude"]) == {"x", "phi", "x1", "x2"} and doc["residual"] <= 1e-10
    from reference import reference

    back = reference(TABLE1, 0.1, 0.1, 45.0, 2 * 2 * math.pi / 45.0, 2, y_init=doc["state"]).y[-1]
    assert np.abs(back - np.array(doc["state"])).max() <= 1e-8


def test_periodic_reports_when_there_is_none():
    proc = run("periodic", "--omega", "70", "--y0", "0.1", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc["period"] is None and doc["state"] is None and "no stable periodic orbit" in doc["message"]


def test_periodic_csv_lists_the_poincare_points():
    proc = run("periodic", "--omega", "80", "--format", "csv")
    header, data = parse_csv(proc.stdout)
    assert header == ["point", "x", "phi", "x1", "x2", "x_dot", "phi_dot", "x1_dot", "x2_dot"]
    assert data.shape == (4, 9)


def test_bifurcation_csv_and_json():
    args = ("bifurcation", "--omega-min", "40", "--omega-max", "80", "--points", "3", "--settle", "100",
            "--samples", "8", "--quiet")
    proc = run(*args)
    assert proc.returncode == 0, proc.stderr
    rows = table_rows(proc.stdout)
    assert rows[0] == ["omega", "direction", "sample", "x", "phi", "x1", "x2"]
    assert len(rows) == 1 + 2 * 3 * 8
    assert {r[1] for r in rows[1:]} == {"up", "down"}
    proc = run(*args, "--format", "json", "--direction", "up")
    doc = json.loads(proc.stdout)
    assert [p["period"] for p in doc["points"]] == [1, 2, None]
    assert doc["points"][2]["lyapunov"] > 0 and doc["points"][0]["lyapunov"] is None
    assert doc["compute_seconds"] > 0


def test_steady_sweep_columns():
    proc = run("sweep", "--response", "steady", "--omega-min", "5", "--omega-max", "50", "--points", "10")
    assert proc.returncode == 0, proc.stderr
    header, data = parse_csv(proc.stdout)
    assert header == [*SWEEP_COLUMNS, "period", "stable"]
    assert list(data[:, -2].astype(int)) == [1] * 8 + [2, 2]
    proc = run("sweep", "--response", "steady", "--points", "40", "--format", "json")
    doc = json.loads(proc.stdout)
    kinds = {b["kind"] for b in doc["bifurcations"]}
    assert {"grazing", "period doubling"} <= kinds and 10 < doc["steady_onset"] < 30
    assert {b["wheel"] for b in doc["bifurcations"] if b["kind"] == "grazing"} == {1, 2}  # which tyre grazes
    assert all(b["wheel"] is None for b in doc["bifurcations"] if b["kind"] != "grazing")


def test_onset_has_both_boundaries():
    proc = run("onset", "--points", "5", "--omega-min", "10", "--omega-max", "50")
    header, data = parse_csv(proc.stdout)
    assert header == ["omega", "y0_onset", "first_wheel", "y0_rest", "first_wheel_rest"]
    assert np.all(data[:, 3] > 0)


def test_road_csv_is_reproducible():
    args = ("road", "--class", "C", "--length", "100", "--dx", "0.5", "--seed", "3", "--tracks", "correlated")
    first, second = run(*args), run(*args)
    assert first.returncode == 0, first.stderr
    assert first.stdout == second.stdout
    header, data = parse_csv(first.stdout)
    assert header == ["distance", "z_left", "z_right"] and data.shape == (201, 3)
    assert not np.array_equal(data[:, 1], data[:, 2])


def test_ride_json_keys_and_units():
    proc = run("ride", "--road", "iso8608", "--class", "C", "--speed", "80", "--length", "200",
               "--dx", "0.05", "--seed", "1", "--tracks", "correlated", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    for key in ("rms_body_acc", "weighted_rms_body_acc", "rms_roll_acc", "weighted_rms_roll_acc", "vdv_body"):
        assert doc[key] > 0
    for key in ("dlc", "min_tyre_force", "airborne_fraction", "max_travel", "rms_travel"):
        assert len(doc[key]) == 2
    assert doc["units"]["min_tyre_force"] == "N" and doc["compute_seconds"] > 0


def test_ride_on_a_bump_and_bad_input():
    proc = run("ride", "--road", "bump", "--height", "0.1", "--speed", "40", "--dx", "0.01")
    assert proc.returncode == 0, proc.stderr
    rows = table_rows(proc.stdout)
    assert rows[0] == ["metric", "value", "unit"]
    values = {r[0]: float(r[1]) for r in rows[1:]}
    assert values["min_tyre_force_left"] == 0.0 and values["airborne_fraction_right"] > 0
    bad_input = ((("--road", "file"), "--file"), (("--class", "Q"), "--class"),
                 (("--speed", "-5"), "--speed"))
    for bad, flag in bad_input:
        proc = run("ride", "--class", "C", "--speed", "50", "--length", "50", *bad)
        assert proc.returncode == 2 and flag in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.parametrize("args, says", [
    (["ride", "--class", "A", "--speed", "1e-6"], "`--length`"),
    (["ride", "--road", "pothole", "--height", "2", "--speed", "30"], "`--height`"),
    (["sweep", "--initial", "steady", "--c", "0", "--omega-min", "6.517264976993", "--omega-max", "7",
      "--points", "3"], "the grid frequency"),
])
def test_errors_name_what_the_command_calls_it(args, says):
    """The library's parameter names (`t_end`, `depth`, `omega`) as the command's own flags or words."""
    proc = run(*args)
    assert proc.returncode == 2 and says in proc.stderr, proc.stderr
    assert not any(f"`{name}`" in proc.stderr for name in ("t_end", "depth", "omega"))


@pytest.mark.parametrize("args", [
    ("simulate", "--samples", "3", "--m", "450", "--y01", "0.02", "--y02", "0.03"),
    ("sweep", "--points", "3", "--m", "450", "--y01", "0.02", "--y02", "0.03"),
    ("onset", "--points", "3", "--m", "450"),
    ("periodic", "--omega", "20", "--format", "csv", "--m", "450", "--y0", "0.02"),
    ("ride", "--road", "bump", "--speed", "40", "--m", "450"),
])
def test_every_csv_says_what_it_was_computed_for(args):
    """The '#' lines carry every vehicle parameter with its unit (read back: the same car), the road,
    and each column's unit; the table under them is unchanged."""
    proc = run(*args)
    assert proc.returncode == 0, proc.stderr
    header = [line[2:] for line in proc.stdout.splitlines() if line.startswith("# ")]
    given = {line.split(" = ")[0]: line.split(" = ")[1] for line in header if " = " in line and "[" in line}
    car = VehicleParams(**{name: float(given[name].split(" [")[0]) for name in
                           ("m", "Ix", "m1", "m2", "b1", "b2", "k", "c", "kt", "kR", "g")})
    assert car == dataclasses.replace(TABLE1, m=450.0)
    assert given["m"].endswith("[kg]") and given["kR"].endswith("[N m/rad]")
    assert any(line.startswith("road:") for line in header)
    if args[0] != "ride":
        units = next(line for line in header if line.startswith("columns: "))
        assert table_rows(proc.stdout)[0] == [item.split(" [")[0] for item in units[9:].split(", ")]
    if "--y02" in args:
        assert "y01 = 0.02 m, y02 = 0.03 m" in next(line for line in header if line.startswith("road:"))


@pytest.mark.parametrize(("args", "flag"), [
    (("simulate", "--p", "0.999999"), "--p"),
    (("simulate", "--m", "0.001"), "fastest mode"),
    (("onset", "--points", "100000"), "--points"),
    (("ride", "--road", "bump", "--speed", "50", "--dx", "5"), "--event-length"),
    (("bifurcation", "--m", "0.001", "--points", "2", "--quiet"), "--settle"),
    (("bifurcation", "--settle", "100000", "--quiet"), "--settle"),
    (("ride", "--speed", "50", "--file", "x.csv"), "--road file"),  # a flag that would be ignored
    (("ride", "--speed", "50", "--road", "bump", "--class", "C"), "--class"),
    (("periodic", "--omega", "20", "--period", "2", "--max-period", "1"), "--max-period"),
    (("sweep", "--response", "steady", "--t-min", "10", "--points", "4"), "--t-min"),
])
def test_refusals_name_what_the_user_typed(args, flag):
    proc = run(*args)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert flag in lines[0]
    assert "t_min" not in lines[0] and "`--b2`" not in lines[0]


def test_a_profile_file_may_carry_comments_and_a_byte_order_mark(tmp_path):
    road = run("road", "--class", "C", "--length", "50", "--dx", "0.1", "--seed", "2")
    assert road.stdout.startswith("# ")  # the package's own header lines
    plain = tmp_path / "plain.csv"
    plain.write_text("".join(line + "\n" for line in road.stdout.splitlines() if not line.startswith("#")))
    marked = tmp_path / "marked.csv"
    marked.write_bytes(b"\xef\xbb\xbf" + road.stdout.encode())
    rides = [run("ride", "--road", "file", "--file", str(f), "--speed", "50", "--format", "json")
             for f in (plain, marked)]
    assert all(r.returncode == 0 for r in rides), [r.stderr for r in rides]
    assert json.loads(rides[0].stdout)["rms_body_acc"] == json.loads(rides[1].stdout)["rms_body_acc"] > 0
    for content, words in ((b"", "empty"), (bytes(range(256)), "not a text")):
        bad = tmp_path / "bad.csv"
        bad.write_bytes(content)
        proc = run("ride", "--road", "file", "--file", str(bad), "--speed", "50")
        assert proc.returncode == 2 and words in proc.stderr and "Traceback" not in proc.stderr


def test_output_that_cannot_be_written_is_one_line_not_a_traceback(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    proc = run("figures", "--out", str(blocker / "sub"), "--only", "2", "--format", "html", "--quiet")
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert proc.stderr.count("\n") == 1 and "cannot write" in proc.stderr
    with open("/dev/full", "w") as full:
        proc = subprocess.run([sys.executable, "-m", "halfcar", "speed", "--omega", "6"], stdout=full,
                              stderr=subprocess.PIPE, text=True, timeout=60)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr and "cannot write" in proc.stderr


def test_help_on_an_ascii_terminal():
    proc = subprocess.run([sys.executable, "-m", "halfcar", "ride", "--help"], capture_output=True, text=True,
                          timeout=60, env={**os.environ, "PYTHONIOENCODING": "ascii"})
    assert proc.returncode == 0 and "Traceback" not in proc.stderr and "--speed" in proc.stdout


def test_ctrl_c_stops_a_bifurcation_diagram_at_once():
    cmd = [sys.executable, "-m", "halfcar", "bifurcation", "--settle", "20000", "--points", "100", "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(4.0)  # past the imports, into the sweeps
    proc.send_signal(signal.SIGINT)
    start = time.monotonic()
    _, err = proc.communicate(timeout=60)
    assert time.monotonic() - start < 15.0  # one frequency per sweep, not the rest of the diagram
    assert proc.returncode == 130 and "interrupted" in err and "Traceback" not in err


def test_negative_numbers_in_any_form_are_values():
    for value in ("-1e3", "-inf", "-nan"):
        proc = run("simulate", "--m", value)
        assert proc.returncode == 2 and "`--m` must be" in proc.stderr, proc.stderr  # the range, not argparse
    assert run("simulate", "--phase", "-1e-3", "--samples", "2").returncode == 0


def test_periodic_without_an_orbit_is_an_error_not_an_empty_table():
    proc = run("periodic", "--omega", "68", "--max-period", "2", "--settle", "50", "--format", "csv")
    assert proc.returncode == 1 and proc.stdout == ""
    assert "no stable periodic orbit" in proc.stderr and "Traceback" not in proc.stderr
    undamped = run("periodic", "--omega", "20", "--c", "0")
    assert undamped.returncode == 2 and "no motion settles" in undamped.stderr
