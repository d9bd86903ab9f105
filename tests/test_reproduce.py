"""`python -m halfcar figures`: the paper's Figs. 2-15 with titled axes, real PNG and offline HTML files."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from halfcar import __main__ as cli
from halfcar import figures, reproduce

ROOT = Path(__file__).resolve().parents[1]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def built():
    return {n: reproduce.build(n) for n in reproduce.PAPER_FIGURES}


def _axes(fig):
    lay = fig.to_plotly_json()["layout"]
    return {k: v for k, v in lay.items() if k.startswith(("xaxis", "yaxis")) and v.get("visible", True)}


def test_the_table_is_figs_2_to_15_with_inputs():
    assert sorted(reproduce.PAPER_FIGURES) == list(range(2, 16))
    for n, spec in reproduce.PAPER_FIGURES.items():
        assert spec.number == n and spec.title and spec.inputs
    assert "not stated" in reproduce.PAPER_FIGURES[14].inputs  # our choice is said


def test_every_paper_figure_has_titled_axes_with_units(built):
    for n, fig in built.items():
        assert fig.data, f"Fig. {n} has no traces"
        assert fig.layout.title.text, f"Fig. {n} has no title"
        axes = _axes(fig)
        assert axes, f"Fig. {n} has no 2-D axes"
        for name, ax in axes.items():
            text = (ax.get("title") or {}).get("text", "")
            if name.startswith("xaxis") and ax.get("showticklabels") is False:
                continue  # shared x axis: titled on the bottom plot
            assert "[" in text and "]" in text, f"Fig. {n} {name} has no unit: {text!r}"
        for scene in (k for k in fig.to_plotly_json()["layout"] if k.startswith("scene")):
            sc = fig.layout[scene]
            for ax in (sc.xaxis, sc.yaxis, sc.zaxis):
                assert "[" in ax.title.text, f"Fig. {n} {scene} axis without unit"


def test_figures_show_the_papers_inputs(built):
    # Fig. 3: unequal road; Fig. 4: y0 = 0.1, omega = 20; Fig. 13: the two anti-roll stiffnesses;
    # Fig. 14: four planes, one per p; Fig. 15: the 21 values of p from 0.30 to 0.50.
    assert "y02 = 0.02 m" in built[3].layout.title.text
    assert "ω = 20 rad/s" in built[4].layout.title.text
    names = [t.name for t in built[13].data]
    assert any("kR = 1000 " in s for s in names) and any("kR = 25000 " in s for s in names)
    planes = [a.text for a in built[14].layout.annotations if "plane" in a.text]
    assert len(planes) == 4 and all(f"p = b1/b = {p:g}" in t for p, t in zip((0.35, 0.4, 0.45, 0.5), planes,
                                                                         strict=True))
    x = built[15].data[0].x
    assert len(x) == 21 and x[0] == pytest.approx(0.30) and x[-1] == pytest.approx(0.50)


def test_write_figures_writes_png_and_offline_html(tmp_path):
    paths = reproduce.write_figures(tmp_path / "out", ("png", "html"), progress=False, only=[2, 15])
    assert [p.name for p in paths] == ["fig02.png", "fig02.html", "fig15.png", "fig15.html"]
    for p in paths:
        assert p.exists()
        if p.suffix == ".png":
            data = p.read_bytes()
            assert data[:8] == PNG_SIGNATURE and len(data) > 10_000
            width = int.from_bytes(data[16:20], "big")
            assert width == reproduce.PNG_SCALE * figures.NORMAL.width  # the width labels are laid out for
        else:
            text = p.read_text(encoding="utf-8")
            assert "<script src=\"https://cdn" not in text  # plotly.js embedded: opens offline
            assert len(text) > 1_000_000 and "Plotly.newPlot" in text


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"formats": ("svg",)}, "`format`"),
        ({"formats": ()}, "`format`"),
        ({"only": [1]}, "`only`"),
        ({"only": [16]}, "`only`"),
        ({"only": []}, "`only`"),
    ],
)
def test_write_figures_bad_input(tmp_path, kwargs, match):
    with pytest.raises(ValueError, match=match):
        reproduce.write_figures(tmp_path, **{"formats": ("html",), "progress": False, **kwargs})


def test_cli_figures_html(tmp_path, capsys):
    assert cli.main(["figures", "--only", "2", "--out", str(tmp_path), "--format", "html", "--quiet"]) == 0
    assert capsys.readouterr().out.split() == [str(tmp_path / "fig02.html")]
    assert (tmp_path / "fig02.html").stat().st_size > 1_000_000


@pytest.mark.parametrize(
    "argv",
    [
        ["figures", "--only", "1", "--out", "OUT"],
        ["figures", "--only", "two", "--out", "OUT"],
        ["figures", "--only", "2", "--out", "OUT", "--format", "gif"],
        ["figures", "--only", "2"],
        ["figures", "--only", "2", "--out", "FILE"],
    ],
)
def test_cli_figures_bad_input_exits_2_with_one_line(tmp_path, argv):
    (tmp_path / "FILE").write_text("")
    argv = [str(tmp_path / a) if a in ("OUT", "FILE") else a for a in argv]
    proc = subprocess.run([sys.executable, "-m", "halfcar", *argv], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "error" in lines[0], proc.stderr


def test_cli_other_commands_do_not_load_plotly():
    code = ("import sys; from halfcar.__main__ import main; main(['speed', '--omega', '6']); "
            "sys.exit('plotly' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
