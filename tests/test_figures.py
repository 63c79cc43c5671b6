"""The papers' figures: one per paper figure, titled with its number, every axis with a unit,
legends off the data, and the quantities the issue asked for (z3 against its 20 % band, Bcl
in test 3, pressures and air masses with their targets on the [Zheng16] figures)."""

import json
import re

import numpy as np
import pytest

import matplotlib

import pneu  # noqa: E402
from pneu import _pneu, figures  # noqa: E402


def test_z3_percent_is_of_the_last_force_step():
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    a = {"time_s": t, "z3_n": np.array([5.0, 100.0, -50.0, 300.0, 30.0])}
    force = [{"time_s": 0.0, "force_n": 0.0}, {"time_s": 1.0, "force_n": 500.0},
             {"time_s": 3.0, "force_n": 1500.0}]
    got = figures.z3_percent_of_step(a, force)
    # before the first step: undefined; then 100/500, -50/500; after 500 -> 1500: 300/1000
    assert np.isnan(got[0]) and got[1:].tolist() == [20.0, -10.0, 30.0, 3.0]


@pytest.fixture(scope="module")
def drawn(tmp_path_factory):
    """Every paper figure of every entry, with the matplotlib figures kept for inspection."""
    out = tmp_path_factory.mktemp("figures")
    kept = {}
    save = figures._save

    def keep(fig, path):
        kept[path.name] = fig
        fig.canvas.draw()  # lay out, so that legend positions are final
        return save(fig, path)

    figures._save = keep
    try:
        written = []
        for name in _pneu.scenario_names():
            text, traces = _pneu.run_scenario(name)
            written += figures.for_entry(name, {lab: tr.arrays() for lab, tr in traces}, json.loads(text), out)
    finally:
        figures._save = save
    return written, kept


def test_one_figure_per_paper_figure(drawn):
    written, _ = drawn
    names = sorted(p.name for p in written)
    want = [f"abry16_fig{n:02d}.png" for n in range(8, 17)] + [f"zheng16_fig{n:02d}.png" for n in range(5, 15)]
    assert sorted(set(names) - {"zheng16_exp2_valves.png"}) == sorted(want)
    assert all(p.stat().st_size > 10_000 for p in written)


def test_titles_units_and_legends_off_the_data(drawn):
    _, kept = drawn
    for name, fig in kept.items():
        title = fig._suptitle.get_text().replace("\n", " ")
        m = re.match(r"\[(Abry16|Zheng16)\] (Fig\. (\d+)|exp\. 2)", title)
        assert m, (name, title)
        if m.group(3):
            assert name.endswith(f"fig{int(m.group(3)):02d}.png"), (name, title)
        for ax in fig.axes:
            if not ax.has_data():
                continue
            assert re.search(r"\[.+\]", ax.get_ylabel()) or ax.get_yticklabels()[0].get_text() in ("exhaust", "−1", "-1"), \
                (name, ax.get_ylabel())
            leg = ax.get_legend()
            if leg is not None:
                # the legend box lies right of the axes box: it cannot cover data
                assert leg.get_window_extent().x0 >= ax.get_window_extent().x1, (name, ax.get_ylabel())


def test_the_quantities_the_papers_discuss_are_shown(drawn):
    _, kept = drawn
    labels = lambda fig: {ln.get_label() for ax in fig.axes for ln in ax.get_lines()}  # noqa: E731
    ylabels = lambda fig: {ax.get_ylabel() for ax in fig.axes}  # noqa: E731
    assert "z3 [% of Fext step]" in ylabels(kept["abry16_fig10.png"])
    band = [p for ax in kept["abry16_fig10.png"].axes for p in ax.patches]
    assert any(np.isclose(p.get_y(), -20) and np.isclose(p.get_height(), 40) for p in band)
    assert "Bcl [N·s/m]" in ylabels(kept["abry16_fig11.png"])
    assert "qmA [g/s]" in ylabels(kept["abry16_fig13.png"])
    f8 = kept["zheng16_fig08.png"]
    assert {"pressure [bar abs]", "air mass [g]"} <= ylabels(f8)
    assert {"ma target (15)", "mb target (15)"} <= labels(f8)
    # the zoom shows the pulse widths: the exp. 1 fill of chamber a takes tens of ms
    zoom = f8.axes[1].get_title()
    widths = [float(w) for w in re.findall(r"(\d+) ms", zoom)]
    assert widths and all(5 <= w <= 100 for w in widths), zoom
    assert {"pressure [bar abs]", "air mass [g]"} <= ylabels(kept["zheng16_fig14.png"])


def test_no_text_is_clipped(drawn):
    # every title, label, tick label and legend entry that is drawn lies inside its figure as
    # saved (the legends stand right of the axes, where a long label could run off the canvas)
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    _, kept = drawn
    for name, fig in kept.items():
        # the saved figure was closed: draw it again on its own canvas (its layout is kept)
        canvas = FigureCanvasAgg(fig)
        canvas.draw()
        tight = fig.get_tightbbox(canvas.get_renderer())  # inches, of what is drawn
        w, h = fig.get_size_inches()
        # a hundredth of an inch (one pixel at the figures' 100 dpi) of slack
        assert tight.x0 >= -0.01 and tight.y0 >= -0.01 and tight.x1 <= w + 0.01 and tight.y1 <= h + 0.01, (
            name, tight.bounds, (w, h))
