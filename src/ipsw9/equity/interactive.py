"""Interactive rolling model selection (issue 17, item 4): which model was chosen when, with
its trailing measure, beside every candidate's.

One self-contained HTML page (:mod:`ipsw9.interactive`).  The candidates' trailing measures are
recomputed from their walk-forward excess returns (``walk_forward.parquet``) with
:func:`ipsw9.equity.adaptive.trailing_measure` and the run's lookback and measure
(``adaptive_info.json``); the chosen model each month and its measure come from
``rolling_selection.parquet``.  Plots: every candidate's trailing measure with the chosen one
marked, a strip of the model chosen each month, and the cumulative excess return of the
selection and of the candidates.  Choosing a model highlights it and reports how often and when
it was chosen; a click on a plot reports that month.
"""

from __future__ import annotations

import html
from typing import Any

import numpy as np
import pandas as pd

from ipsw9.equity.adaptive import trailing_measure
from ipsw9.interactive import page_html

__all__ = ["candidate_measures", "selection_data", "selection_page"]

_SELECTION = "rolling_selection"


def candidate_measures(walk_forward: pd.DataFrame, lookback: int, measure: str
                       ) -> tuple[pd.DatetimeIndex, list[str], np.ndarray]:
    """Trailing measure of each candidate strategy on the monthly grid of ``walk_forward``.

    Returns the months ``(M,)``, the candidate names ``C`` (every strategy but the selection
    itself, in table order) and the measures ``(C, M)`` (NaN until a full window): entry
    ``[c, m]`` uses the excess returns of months ``[m - lookback, m)``, what the selection used
    to choose month ``m``.
    """
    wf = walk_forward[walk_forward["strategy"] != _SELECTION]
    names = list(dict.fromkeys(wf["strategy"].astype(str)))
    excess = wf.pivot(index="date", columns="strategy", values="excess").sort_index()
    months = pd.DatetimeIndex(excess.index)
    tm = trailing_measure(excess[names].to_numpy(dtype=float).T, lookback, measure)
    return months, names, tm


def _ms(dates: Any) -> list[int]:
    """Milliseconds since the epoch (whatever the datetime unit pandas read)."""
    return pd.DatetimeIndex(dates).as_unit("ms").asi8.tolist()


def _floats(a: np.ndarray) -> list[float | None]:
    return [float(v) if np.isfinite(v) else None for v in np.asarray(a, dtype=float)]


def selection_data(selection: pd.DataFrame, walk_forward: pd.DataFrame, lookback: int,
                   measure: str) -> dict[str, Any]:
    """The page's data: months (ms since the epoch), candidates' measures and cumulative excess,
    and per month of the selection the chosen model, its measure and the period."""
    months, names, tm = candidate_measures(walk_forward, lookback, measure)
    ms = _ms(months)
    ex = walk_forward.pivot(index="date", columns="strategy", values="excess").reindex(months)
    cum = {n: _floats(ex[n].cumsum(skipna=True).where(ex[n].notna())) for n in ex.columns}
    sel = selection.sort_values("date")
    return {
        "months": ms, "candidates": names, "lookback": int(lookback), "measure": measure,
        "trailing": {n: _floats(tm[i]) for i, n in enumerate(names)},
        "cumulative_excess": cum,
        "selection": {
            "months": _ms(sel["date"]),
            "dates": [d.strftime("%Y-%m-%d") for d in pd.DatetimeIndex(sel["date"])],
            "chosen": sel["chosen"].astype(str).tolist(),
            "trailing": _floats(sel["trailing_measure"]),
            "excess": _floats(sel["excess"]),
            "period": sel["period"].astype(str).tolist(),
        },
    }


_JS = r"""
(function () {
  const D = ipsw9.data;
  const S = D.selection;
  const Q = ipsw9.equity = {};
  const el = id => document.getElementById(id);
  Q.highlight = function (name) {
    for (const c of D.candidates) {
      const r = ipsw9.model('line-' + c);
      const on = name === 'all' || name === c;
      r.glyph.line_alpha = on ? 0.95 : 0.12;
      r.glyph.line_width = name === c ? 3.5 : 1.5;
      const k = ipsw9.model('cum-' + c);
      k.glyph.line_alpha = on ? 0.9 : 0.12;
      k.glyph.line_width = name === c ? 3 : 1.2;
    }
    if (name === 'all') {
      el('model-summary').textContent = S.chosen.length + ' months selected among ' +
        D.candidates.length + ' candidates (trailing ' + D.lookback + '-month ' + D.measure + ')';
      Q.current = {name, count: S.chosen.length};
      return;
    }
    const idx = S.chosen.map((c, i) => c === name ? i : -1).filter(i => i >= 0);
    const txt = idx.length ? ' (first ' + S.dates[idx[0]] + ', last ' + S.dates[idx[idx.length - 1]] +
      '; mean trailing measure when chosen ' +
      (idx.reduce((a, i) => a + S.trailing[i], 0) / idx.length).toFixed(3) + ')' : '';
    el('model-summary').textContent = name + ': chosen in ' + idx.length + ' of ' +
      S.chosen.length + ' months' + txt;
    Q.current = {name, count: idx.length};
  };
  Q.monthAt = function (x) {  // nearest selection month to a click (x in ms)
    let best = 0, bd = Infinity;
    for (let i = 0; i < S.months.length; i++) {
      const d = Math.abs(S.months[i] - x);
      if (d < bd) { bd = d; best = i; }
    }
    const t = S.trailing[best];
    el('selected-month').textContent = S.dates[best] + ': ' + S.chosen[best] +
      ' (trailing measure ' + (t === null ? 'n/a' : t.toFixed(3)) + ', ' + S.period[best] + ')';
    ipsw9.model('month-marker').data = {x: [S.months[best]]};
    Q.month = best;
  };
  el('model').addEventListener('change', ev => Q.highlight(ev.target.value));
  ipsw9.whenReady(D.candidates.map(c => 'line-' + c).concat(['month-marker']), function () {
    Q.highlight(el('model').value);
    Q.monthAt(S.months[S.months.length - 1]);
    document.body.dataset.ready = '1';
  });
})();
"""


def selection_page(selection: pd.DataFrame, walk_forward: pd.DataFrame, lookback: int,
                   measure: str) -> str:
    """The self-contained rolling-selection page (HTML text)."""
    from bokeh.models import ColumnDataSource, CustomJS, HoverTool, Range1d, Span
    from bokeh.palettes import Category10_10
    from bokeh.plotting import figure

    d = selection_data(selection, walk_forward, lookback, measure)
    names = d["candidates"]
    colour = {n: Category10_10[i % 10] for i, n in enumerate(names)}
    # Bokeh's datetime axes count milliseconds since the epoch: pass those, not datetime64
    # (whose unit varies with the pandas version).
    x = np.array(d["months"], dtype=float)
    xs = np.array(d["selection"]["months"], dtype=float)
    day = 86400e3
    lo, hi = x.min() - 20 * day, x.max() + 20 * day
    tools = "xpan,xwheel_zoom,box_zoom,reset,save"
    # the same left border on every plot lines their time axes up
    common = {"width": 1000, "x_axis_type": "datetime", "tools": tools, "min_border_left": 120}

    p_tm = figure(title=f"Trailing {lookback}-month {measure} of each candidate (dots: the "
                        "model chosen that month; click a legend entry to hide it)", height=360,
                  x_range=Range1d(lo, hi), y_axis_label=measure, **common)
    for n in names:
        p_tm.line(x, np.array(d["trailing"][n], dtype=float), color=colour[n], line_width=1.5,
                  legend_label=n, name=f"line-{n}")
    chosen = d["selection"]["chosen"]
    src = ColumnDataSource({"x": xs, "y": np.array(d["selection"]["trailing"], dtype=float),
                            "chosen": chosen, "colour": [colour.get(c, "#000") for c in chosen],
                            "date": d["selection"]["dates"]})
    p_tm.scatter("x", "y", source=src, color="colour", size=8, line_color="black")
    p_tm.legend.click_policy = "hide"
    p_tm.legend.label_text_font_size = "8pt"
    p_tm.legend.orientation = "horizontal"
    p_tm.add_layout(p_tm.legend[0], "below")

    p_strip = figure(title="Model chosen each month", height=40 + 26 * len(names),
                     y_range=list(reversed(names)), x_range=p_tm.x_range, **common)
    p_strip.rect("x", "chosen", width=28 * day, height=0.8, source=src, color="colour")
    p_strip.add_tools(HoverTool(tooltips=[("month", "@date"), ("chosen", "@chosen"), ("trailing", "@y{0.000}")]))

    p_cum = figure(title="Cumulative excess return over the index (sum of monthly excess)",
                   height=300, x_range=p_tm.x_range, y_axis_label="cumulative excess",
                   **common)
    for n in names:
        p_cum.line(x, np.array(d["cumulative_excess"][n], dtype=float), color=colour[n],
                   line_width=1.2, name=f"cum-{n}")
    if _SELECTION in d["cumulative_excess"]:
        p_cum.line(x, np.array(d["cumulative_excess"][_SELECTION], dtype=float), color="black",
                   line_width=3, legend_label="rolling selection")
        p_cum.legend.location = "top_left"

    per = d["selection"]["period"]
    if "test" in per:
        start = xs[per.index("test")]
        for p in (p_tm, p_strip, p_cum):
            p.add_layout(Span(location=float(start), dimension="height",
                              line_dash="dashed", line_color="#777"))
    marker = ColumnDataSource({"x": [d["selection"]["months"][-1]]}, name="month-marker")
    for p in (p_tm, p_strip, p_cum):
        p.vspan("x", source=marker, line_color="#e6007e", line_width=2)
        p.js_on_event("tap", CustomJS(code="ipsw9.equity.monthAt(cb_obj.x);"))

    options = '<option value="all">all candidates</option>' + "".join(
        f'<option value="{html.escape(n)}">{html.escape(n)}</option>' for n in names)
    body = f"""
<h1>Equity ranking (chapter 4): rolling model selection</h1>
<p class="note">Each month the rolling selection trades the candidate with the best trailing
{lookback}-month {html.escape(measure)} of excess return over the index, computed from the months
before it (walk-forward: nothing after the month is used). Top: every candidate's trailing measure,
with the chosen model's marked; middle: which model was chosen when; bottom: cumulative excess
returns. The dashed line starts the test period. Choose a model to highlight it; click a plot to
read that month.</p>
<div class="controls">
  <label>Model: <select id="model">{options}</select></label>
  <span id="model-summary" class="readout"></span>
</div>
<div class="controls"><span>Month: <span id="selected-month" class="readout"></span></span></div>
<div id="selection">{{plot:tm}}{{plot:strip}}{{plot:cum}}</div>
"""
    return page_html("Rolling model selection", body,
                     {"tm": p_tm, "strip": p_strip, "cum": p_cum}, d, _JS)
