"""Interactive per-well logs (issue 17, item 4): pick a held-out well, a method and a tuning
protocol and see the true log beside its leave-one-well-out prediction.

One self-contained HTML page (:mod:`ipsw9.interactive`): the log against two-way time (ms,
increasing downwards, as a well log is read), the crossplot of predicted against true with the
1:1 line, and a read-out of the pair's sample count and Pearson correlation computed in the page
from the plotted samples, beside the pipeline's own score (``scores.parquet``).
"""

from __future__ import annotations

import html
from typing import Any

import numpy as np
import pandas as pd

from ipsw9.interactive import page_html
from ipsw9.reservoir.figures import _label

__all__ = ["logs_data", "logs_page"]


def _key(method: str, protocol: str, well: str) -> str:
    return f"{method}|{protocol}|{well}"


def _floats(a: np.ndarray) -> list[float | None]:
    return [float(v) if np.isfinite(v) else None for v in np.asarray(a, dtype=float)]


def logs_data(predictions: pd.DataFrame, scores: pd.DataFrame, target: str = "velocity"
              ) -> dict[str, Any]:
    """The page's data: per ``(method, protocol, well)`` the samples in time order and the score.

    ``predictions`` in ``PREDICTIONS_SCHEMA`` (method, protocol, well, time_ms, true,
    predicted), ``scores`` in ``SCORES_SCHEMA``.
    """
    series = {}
    for (m, p, w), g in predictions.groupby(["method", "protocol", "well"], sort=True):
        g = g.sort_values("time_ms")
        series[_key(m, p, w)] = {"t": _floats(g["time_ms"]), "true": _floats(g["true"]),
                                 "pred": _floats(g["predicted"])}
    sc = {_key(r.method, r.protocol, r.well): {
        "n": int(r.n), "correlation": None if pd.isna(r.correlation) else float(r.correlation),
        "l2_error_sigma": float(r.l2_error_sigma)} for r in scores.itertuples()}
    return {"methods": sorted(predictions["method"].unique().tolist()),
            # nested (honest) first: the page opens on it
            "protocols": sorted(predictions["protocol"].unique().tolist(),
                                key=lambda p: (p != "nested", p)),
            "wells": sorted(predictions["well"].unique().tolist()),
            "series": series, "scores": sc, "target_label": _label(target)}


_JS = r"""
(function () {
  const D = ipsw9.data;
  const R = ipsw9.reservoir = {};
  const el = id => document.getElementById(id);
  function pearson(a, b) {
    const n = a.length;
    if (n < 2) return NaN;
    let ma = 0, mb = 0;
    for (let i = 0; i < n; i++) { ma += a[i]; mb += b[i]; }
    ma /= n; mb /= n;
    let sab = 0, saa = 0, sbb = 0;
    for (let i = 0; i < n; i++) {
      const da = a[i] - ma, db = b[i] - mb;
      sab += da * db; saa += da * da; sbb += db * db;
    }
    return sab / Math.sqrt(saa * sbb);
  }
  R.show = function () {
    const key = [el('method').value, el('protocol').value, el('well').value].join('|');
    const s = D.series[key];
    const sc = D.scores[key];
    if (!s) {
      el('log-summary').textContent = 'no predictions for ' + key.replace(/\|/g, ', ');
      ipsw9.model('log-source').data = {t: [], true: [], pred: []};
      R.current = {key, n: 0, r: null};
      return;
    }
    const ok = s.t.map((_, i) => s.true[i] !== null && s.pred[i] !== null);
    const t = s.t.filter((_, i) => ok[i]), tr = s.true.filter((_, i) => ok[i]),
          pr = s.pred.filter((_, i) => ok[i]);
    ipsw9.model('log-source').data = {t: t, true: tr, pred: pr};
    const lo = Math.min(...tr, ...pr), hi = Math.max(...tr, ...pr);
    ipsw9.model('one-to-one').data = {x: [lo, hi], y: [lo, hi]};
    const r = pearson(tr, pr);
    R.current = {key, n: t.length, r};
    el('log-summary').textContent = t.length + ' samples; correlation r = ' + r.toFixed(3) +
      (sc && sc.correlation !== null ? ' (scores.parquet: ' + sc.correlation.toFixed(3) +
       ', L2 error ' + sc.l2_error_sigma.toFixed(3) + ' sd)' : '');
  };
  for (const id of ['well', 'method', 'protocol']) el(id).addEventListener('change', R.show);
  ipsw9.whenReady(['log-source', 'one-to-one'], function () {
    R.show();
    document.body.dataset.ready = '1';
  });
})();
"""


def logs_page(predictions: pd.DataFrame, scores: pd.DataFrame, target: str = "velocity",
              synthetic: bool = False) -> str:
    """The self-contained per-well log page (HTML text)."""
    from bokeh.models import ColumnDataSource
    from bokeh.plotting import figure

    d = logs_data(predictions, scores, target)
    label = d["target_label"]
    first = d["series"].get(_key(d["methods"][0], d["protocols"][0], d["wells"][0]),
                            {"t": [], "true": [], "pred": []})
    src = ColumnDataSource({"t": first["t"], "true": first["true"], "pred": first["pred"]},
                           name="log-source")
    log = figure(title="Held-out well: true and predicted log", width=430, height=620,
                 x_axis_label=label, y_axis_label="two-way time (ms)",
                 tools="pan,wheel_zoom,box_zoom,reset,save,hover",
                 tooltips=[("t", "@t ms"), ("true", "@true{0.0}"), ("predicted", "@pred{0.0}")])
    log.y_range.flipped = True  # time increases downwards, as a log is read
    log.line("true", "t", source=src, color="#d62728", line_width=1.4, legend_label="true")
    log.line("pred", "t", source=src, color="#1f77b4", line_width=1.8, legend_label="predicted")
    log.legend.location = "bottom_right"
    cross = figure(title="Predicted against true", width=430, height=430,
                   x_axis_label=f"true {label}", y_axis_label=f"predicted {label}",
                   tools="pan,wheel_zoom,box_zoom,reset,save")
    cross.scatter("true", "pred", source=src, size=5, alpha=0.6, color="#1f77b4")
    one = ColumnDataSource({"x": [0.0, 1.0], "y": [0.0, 1.0]}, name="one-to-one")
    cross.line("x", "y", source=one, color="#555", line_dash="dashed", legend_label="1:1")
    cross.legend.location = "top_left"

    def options(values: list[str]) -> str:
        return "".join(f'<option value="{html.escape(v)}">{html.escape(v)}</option>'
                       for v in values)

    kind = "synthetic wells (planted truth)" if synthetic else "the input wells"
    body = f"""
<h1>Reservoir prediction (chapter 5): per-well logs</h1>
<p class="note">Leave-one-well-out predictions of {html.escape(label)} on {kind}: each well's log
is predicted by a model fitted on the other wells. Choose a well, a method and the tuning protocol
(nested: hyperparameters chosen by an inner leave-one-well-out on the training wells only;
chapter: chosen on the same outer score that is reported, as the proceedings did).
The correlation is computed here from the plotted samples; the value in brackets is the
pipeline's score for the same well.</p>
<div class="controls">
  <label>Well: <select id="well">{options(d["wells"])}</select></label>
  <label>Method: <select id="method">{options(d["methods"])}</select></label>
  <label>Protocol: <select id="protocol">{options(d["protocols"])}</select></label>
  <span id="log-summary" class="readout"></span>
</div>
<div class="plots">
  <div id="log" class="plot">{{plot:log}}</div>
  <div id="crossplot" class="plot">{{plot:cross}}</div>
</div>
"""
    return page_html("Reservoir per-well logs", body, {"log": log, "cross": cross}, d, _JS)
