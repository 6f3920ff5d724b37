"""Local-spectrum explorer: the S-transform cube in a browser (issue 17, item 3).

The page shows the section (with the k-means pseudosection as a toggleable overlay), the local
amplitude spectrum ``|S[ky, kx; y, x]|`` of a clicked pixel on the voice grid with that pixel's
picked peaks (``peaks.parquet``) marked, and the amplitude map of a chosen voice over the
section.

Two modes share one page:

* **embedded** (:func:`explorer_page`, written by the workflow): a self-contained HTML file
  holding a *decimated* cube.  Decimation keeps every voice and every ``stride``-th sample and
  trace (rows and columns ``0, stride, 2 stride, ...``), no averaging, so each embedded value is
  the cube's value at a kept pixel (:func:`decimate_cube`); the smallest stride whose page fits
  the size budget is used (:func:`choose_stride`) and the page states it.  A click snaps to the
  nearest kept pixel.
* **server** (:func:`serve`, ``python -m ipsw9.seismic.explore results/seismic``): a small
  HTTP server on the loopback interface that reads the full-resolution cube's files, one
  pixel's spectrum (``nky nkx`` values) or one voice per request, for sections too big to embed.

Wavenumbers are in cycles/sample (ky, along the samples) and cycles/trace (kx), as in the cube;
the voice grid holds the half plane ``kx >= 0``.
"""

from __future__ import annotations

import argparse
import html
import ipaddress
import json
import math
import os
import sys
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from http.server import BaseHTTPRequestHandler, HTTPServer
from pathlib import Path
from typing import Any
from urllib.parse import parse_qs, urlparse

import numpy as np

from ipsw9.interactive import b64_float32, page_html, script_json
from ipsw9.io import read_columns, read_json
from ipsw9.seismic.stransform import STCube, open_cube

__all__ = [
    "Decimation",
    "ExplorerData",
    "choose_stride",
    "decimate_cube",
    "explorer_page",
    "load_explorer",
    "load_explorer_files",
    "peaks_grid",
    "serve",
    "write_explorer",
]

# base64 turns 3 bytes into 4 characters.
_B64 = 4 / 3
# Share of the budget the section and the pseudosection (drawn at full resolution when they fit)
# may take; the rest goes to the cube.
_SECTION_SHARE = 0.1


@dataclass(frozen=True)
class Decimation:
    """How the cube was cut down for embedding.

    ``stride``: every ``stride``-th sample and trace kept (rows/columns ``0, stride, ...``);
    ``kept_shape``: ``(ceil(Ny/stride), ceil(Nx/stride))``; ``section_stride``: the same for the
    drawn section and pseudosection; sizes in bytes (``page_bytes`` is the whole HTML file).
    """

    stride: int
    section_stride: int
    full_shape: tuple[int, int]
    kept_shape: tuple[int, int]
    n_voices: int
    cube_bytes_full: int
    cube_bytes_kept: int
    budget_bytes: int
    page_bytes: int = 0

    def describe(self) -> str:
        ny, nx = self.full_shape
        ky, kx = self.kept_shape
        how = ("full resolution, nothing dropped" if self.stride == 1 else
               f"every {_ordinal(self.stride)} sample and trace kept (rows and columns 0, {self.stride}, "
               f"{2 * self.stride}, ...), values exactly the cube's at those pixels, no averaging")
        return (f"Cube of {self.n_voices} voices on {ny} x {nx} pixels "
                f"({self.cube_bytes_full / 2**20:.1f} MiB float32): {how}; {ky} x {kx} pixels "
                f"embedded ({self.cube_bytes_kept / 2**20:.1f} MiB float32) to keep the page within "
                f"its {self.budget_bytes / 2**20:.1f} MiB budget. Section drawn with stride "
                f"{self.section_stride}. For full resolution "
                f"serve the cube: python -m ipsw9.seismic.explore <results>/seismic")


def _ordinal(n: int) -> str:
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def _kept(n: int, stride: int) -> int:
    return -(-n // stride)


def _stride_for(bytes_at_stride_1: float, budget: float, ny: int, nx: int) -> int | None:
    """Smallest stride ``s`` with ``bytes_at_stride_1 * kept(s) / (ny nx) <= budget``."""
    if budget <= 0:
        return None
    per_pixel = bytes_at_stride_1 / (ny * nx)
    s = max(1, math.floor(math.sqrt(bytes_at_stride_1 / budget)))
    while per_pixel * _kept(ny, s) * _kept(nx, s) > budget:
        s += 1
        if s > max(ny, nx):
            return None
    while s > 1 and per_pixel * _kept(ny, s - 1) * _kept(nx, s - 1) <= budget:
        s -= 1
    return s


def choose_stride(cube_shape: Sequence[int], n_peaks: int, budget_bytes: float,
                  fixed_bytes: float) -> int:
    """Smallest spatial stride whose embedded cube and peaks fit ``budget - fixed`` bytes.

    Per kept pixel the page holds ``nky nkx`` float32 amplitudes and ``3 n_peaks`` float32 peak
    values (ky, kx, amplitude), base64 encoded.  Raises ``ValueError`` if even one pixel does
    not fit.
    """
    nky, nkx, ny, nx = (int(v) for v in cube_shape)
    full = _B64 * 4 * (nky * nkx + 3 * n_peaks) * ny * nx
    s = _stride_for(full, budget_bytes - fixed_bytes, ny, nx)
    if s is None:
        raise ValueError(f"seismic.explorer.max_mb = {budget_bytes / 2**20:.2f} MiB is too small: "
                         f"the page without the cube already takes {fixed_bytes / 2**20:.2f} MiB")
    return s


def decimate_cube(cube: STCube, stride: int) -> np.ndarray:
    """Cube amplitudes at every ``stride``-th sample and trace, shape ``(nky, nkx, ny', nx')``.

    Read one voice at a time (memory: the output plus one voice), float32.
    """
    if stride < 1:
        raise ValueError(f"stride must be >= 1, got {stride}")
    nky, nkx, ny, nx = cube.shape
    out = np.empty((nky, nkx, _kept(ny, stride), _kept(nx, stride)), dtype=np.float32)
    for i in range(nky):
        for j in range(nkx):  # one voice (a whole image) per step
            out[i, j] = cube.voice(i, j)[::stride, ::stride]
    return out


def peaks_grid(peaks: Mapping[str, Any], shape: tuple[int, int], stride: int = 1
               ) -> dict[str, np.ndarray]:
    """Picked peaks at the kept pixels: ``ky, kx, amplitude`` each ``(ny', nx', n_peaks)``.

    ``peaks`` is the ``peaks.parquet`` table (one row per pixel and rank), as numpy columns
    (:func:`load_explorer_files`) or a DataFrame; rows of pixels off the kept grid are dropped.
    Raises ``ValueError`` if a kept pixel lacks a rank.
    """
    ny, nx = shape
    y, x, rank = (np.asarray(peaks[c]) for c in ("y", "x", "rank"))
    keep = np.flatnonzero((y % stride == 0) & (x % stride == 0))
    keep = keep[np.lexsort((rank[keep], x[keep], y[keep]))]  # by (y, x, rank)
    n = int(rank.max()) + 1
    ky, kx = _kept(ny, stride), _kept(nx, stride)
    if keep.size != ky * kx * n:
        raise ValueError(f"peaks table has {keep.size} rows on the kept {ky} x {kx} grid; "
                         f"expected {ky * kx * n} ({n} peaks per pixel)")
    return {c: np.asarray(peaks[c])[keep].astype(np.float32).reshape(ky, kx, n)
            for c in ("ky", "kx", "amplitude")}


@dataclass
class ExplorerData:
    """What the explorer shows: section ``(Ny, Nx)``, pseudosection classes ``(Ny, Nx)`` int,
    the cube, the peaks table (its columns: numpy arrays, or a DataFrame) and the section's
    metadata (``image.json``)."""

    section: np.ndarray
    classes: np.ndarray
    cube: STCube
    peaks: Mapping[str, Any]
    meta: dict[str, Any]

    def __post_init__(self) -> None:
        shp = tuple(self.cube.shape[2:])
        if self.section.shape != shp or self.classes.shape != shp:
            raise ValueError(f"section {self.section.shape}, classes {self.classes.shape} and "
                             f"cube pixels {shp} must agree")


_Path = str | os.PathLike[str]


def load_explorer_files(image: _Path, meta: _Path, classes: _Path, peaks: _Path, cube: _Path
                        ) -> ExplorerData:
    """Read the explorer's inputs; the cube (its ``.json`` sidecar or tile index) is opened,
    not read (its values are read on request), and of the peaks only the position, ky, kx and
    amplitude columns, validated as numpy columns (:func:`ipsw9.io.read_columns`: no pandas;
    the F3 job alone, six alternations, medians 1.5 -> 1.15 CPU s)."""
    from ipsw9.seismic.peaks import PEAKS_SCHEMA

    cols = ["y", "x", "rank", "ky", "kx", "amplitude"]
    return ExplorerData(
        section=np.load(image), classes=np.load(classes), cube=open_cube(cube),
        peaks=read_columns(peaks, PEAKS_SCHEMA.select(cols), columns=cols), meta=read_json(meta))


def load_explorer(seismic_dir: _Path) -> ExplorerData:
    """Read a seismic results folder (``image.npy``, ``image.json``, ``classes.npy``,
    ``cube/cube.json``, ``peaks.parquet``) for the explorer."""
    d = Path(seismic_dir)
    return load_explorer_files(d / "image.npy", d / "image.json", d / "classes.npy",
                               d / "peaks.parquet", d / "cube" / "cube.json")


# --------------------------------------------------------------------------------------- page

_JS = r"""
(function () {
  const D = ipsw9.data;
  const NV = D.nky * D.nkx;
  const NP = D.n_peaks;
  const E = ipsw9.explorer = {pixel: null, voice: null};
  let cube = null, pk = null;
  if (D.mode === 'embedded') {
    cube = ipsw9.f32(D.cube);
    pk = {ky: ipsw9.f32(D.peaks.ky), kx: ipsw9.f32(D.peaks.kx), amp: ipsw9.f32(D.peaks.amplitude)};
  }
  const finite = a => Array.from(a).filter(Number.isFinite);
  function range(a) {
    const f = finite(a);
    if (!f.length) return [0, 1];
    let lo = Math.min(...f), hi = Math.max(...f);
    if (!(hi > lo)) hi = lo + 1e-12;
    return [lo, hi];
  }
  async function getPixel(iy, ix) {  // indices on the kept grid
    if (cube) {
      const n = D.kept_ny * D.kept_nx, o = iy * D.kept_nx + ix;
      const spec = new Float32Array(NV);
      for (let v = 0; v < NV; v++) spec[v] = cube[v * n + o];
      const s = o * NP, e = s + NP;
      return {spec, ky: pk.ky.slice(s, e), kx: pk.kx.slice(s, e), amp: pk.amp.slice(s, e)};
    }
    const r = await fetch('pixel?y=' + iy * D.stride + '&x=' + ix * D.stride);
    if (!r.ok) throw new Error('pixel request failed: ' + r.status);
    const j = await r.json();
    return {spec: ipsw9.f32(j.spectrum), ky: j.peaks.ky, kx: j.peaks.kx, amp: j.peaks.amplitude};
  }
  async function getVoice(v) {
    if (cube) {
      const n = D.kept_ny * D.kept_nx;
      return {flat: cube.subarray(v * n, (v + 1) * n), h: D.kept_ny, w: D.kept_nx, stride: D.stride};
    }
    const r = await fetch('voice?v=' + v);
    if (!r.ok) throw new Error('voice request failed: ' + r.status);
    const j = await r.json();
    return {flat: ipsw9.f32(j.data), h: j.shape[0], w: j.shape[1], stride: j.stride};
  }
  E.selectPixel = async function (y, x) {  // full-resolution sample and trace indices
    const iy = Math.min(D.kept_ny - 1, Math.max(0, Math.round(y / D.stride)));
    const ix = Math.min(D.kept_nx - 1, Math.max(0, Math.round(x / D.stride)));
    const p = await getPixel(iy, ix);
    const src = ipsw9.model('spectrum-source');
    src.data = Object.assign({}, src.data, {amp: Array.from(p.spec)});
    const [lo, hi] = range(p.spec);
    const m = ipsw9.model('spectrum-mapper'); m.low = lo; m.high = hi;
    const keep = Array.from(p.amp).map((a, i) => Number.isFinite(a) && Number.isFinite(p.ky[i]));
    const pick = a => Array.from(a).filter((_, i) => keep[i]);
    ipsw9.model('peaks-source').data = {kx: pick(p.kx), ky: pick(p.ky), amplitude: pick(p.amp),
                                        rank: keep.map((_, i) => i).filter(i => keep[i])};
    const yy = iy * D.stride, xx = ix * D.stride;
    ipsw9.model('pixel-source').data = {x: [xx + 0.5], y: [yy + 0.5]};
    E.pixel = [yy, xx];
    document.getElementById('selected-pixel').textContent = yy + ', ' + xx;
  };
  E.selectAt = function (x, y) { return E.selectPixel(Math.floor(y), Math.floor(x)); };
  E.selectVoice = async function (v) {
    v = Math.min(NV - 1, Math.max(0, v | 0));
    const q = await getVoice(v);
    const src = ipsw9.model('voice-source');
    src.data = {image: [ipsw9.image(src.data.image[0], q.flat, q.h, q.w)], x: [0.5 - q.stride / 2],
                y: [0.5 - q.stride / 2], dw: [q.w * q.stride], dh: [q.h * q.stride]};
    const [lo, hi] = range(q.flat);
    const m = ipsw9.model('voice-mapper'); m.low = lo; m.high = hi;
    const iky = Math.floor(v / D.nkx), ikx = v % D.nkx;
    ipsw9.model('voice-marker').data = {kx: [D.kx[ikx]], ky: [D.ky[iky]]};
    E.voice = v;
    const sel = document.getElementById('voice');
    if (sel.value !== String(v)) sel.value = String(v);
    document.getElementById('selected-voice').textContent =
      'ky = ' + D.ky[iky].toFixed(4) + ', kx = ' + D.kx[ikx].toFixed(4);
  };
  E.voiceAt = function (kx, ky) {  // nearest voice to a click on the spectrum
    let best = 0, bd = Infinity;
    for (let i = 0; i < D.nky; i++) for (let j = 0; j < D.nkx; j++) {
      const d = (D.ky[i] - ky) ** 2 + (D.kx[j] - kx) ** 2;
      if (d < bd) { bd = d; best = i * D.nkx + j; }
    }
    return E.selectVoice(best);
  };
  document.getElementById('voice').addEventListener('change', ev => E.selectVoice(+ev.target.value));
  document.getElementById('overlay').addEventListener('change', ev => {
    ipsw9.model('classes-renderer').visible = ev.target.checked;
  });
  ipsw9.whenReady(['spectrum-source', 'voice-source', 'classes-renderer'], async function () {
    ipsw9.model('classes-renderer').visible = document.getElementById('overlay').checked;
    await E.selectVoice(D.initial_voice);
    await E.selectPixel(D.initial_pixel[0], D.initial_pixel[1]);
    document.body.dataset.ready = '1';
  });
})();
"""


def _figures(data: ExplorerData, section_stride: int, voice_init: np.ndarray,
             voice_stride: int) -> dict[str, Any]:
    """The three Bokeh figures (section, spectrum, voice map) with named models."""
    from bokeh.models import ColumnDataSource, CustomJS, LinearColorMapper, Range1d
    from bokeh.palettes import Category10_10, Greys256, Viridis256
    from bokeh.plotting import figure

    ny, nx = data.section.shape
    nky, nkx = data.cube.shape[:2]
    width = 520
    height = int(min(700, max(200, width * ny / nx)))
    xr, yr = Range1d(0, nx), Range1d(ny, 0)  # samples increase downwards
    tools = "pan,wheel_zoom,box_zoom,reset,save"

    def section_like(title: str, name: str):
        p = figure(title=title, name=name, width=width, height=height, x_range=xr, y_range=yr,
                   tools=tools, x_axis_label="trace", y_axis_label="sample")
        p.grid.visible = False
        return p

    t = section_stride
    sec = data.section[::t, ::t].astype(np.float32)
    clip = float(np.nanpercentile(np.abs(sec), 99)) or 1.0
    p_sec = section_like("Section (click a pixel)", "section-figure")
    p_sec.image(image=[sec], x=0.5 - t / 2, y=0.5 - t / 2, dw=sec.shape[1] * t,
                dh=sec.shape[0] * t,
                color_mapper=LinearColorMapper(palette=Greys256, low=-clip, high=clip))
    cls = data.classes[::t, ::t].astype(np.float32)
    n_cls = max(1, int(np.nanmax(cls)) + 1)
    pal = [Category10_10[i % 10] for i in range(n_cls)]
    p_sec.image(image=[cls], x=0.5 - t / 2, y=0.5 - t / 2, dw=cls.shape[1] * t,
                dh=cls.shape[0] * t, global_alpha=0.45, name="classes-renderer",
                color_mapper=LinearColorMapper(palette=pal, low=-0.5, high=n_cls - 0.5))
    pix = ColumnDataSource({"x": [0.5], "y": [0.5]}, name="pixel-source")
    p_sec.scatter("x", "y", source=pix, marker="circle_cross", size=14, fill_alpha=0,
                  line_color="#e6007e", line_width=2)

    s = voice_stride
    vh, vw = voice_init.shape
    p_voice = section_like("Amplitude of the selected voice", "voice-figure")
    vsrc = ColumnDataSource({"image": [voice_init.astype(np.float32)], "x": [0.5 - s / 2],
                             "y": [0.5 - s / 2], "dw": [vw * s], "dh": [vh * s]},
                            name="voice-source")
    vmap = LinearColorMapper(palette=Viridis256, low=float(np.nanmin(voice_init)),
                             high=float(np.nanmax(voice_init)) + 1e-12, name="voice-mapper")
    p_voice.image(image="image", x="x", y="y", dw="dw", dh="dh", source=vsrc,
                  color_mapper=vmap)
    p_voice.scatter("x", "y", source=pix, marker="circle_cross", size=14, fill_alpha=0,
                    line_color="#e6007e", line_width=2)

    ky, kx = data.cube.ky_cps, data.cube.kx_cps
    (cy, wy), (cx, wx) = _cells(ky), _cells(kx)
    KY, KX = np.meshgrid(ky, kx, indexing="ij")
    CY, CX = np.meshgrid(cy, cx, indexing="ij")
    WY, WX = np.meshgrid(wy, wx, indexing="ij")
    ssrc = ColumnDataSource({"kx": KX.ravel(), "ky": KY.ravel(), "cx": CX.ravel(),
                             "cy": CY.ravel(), "w": WX.ravel(), "h": WY.ravel(),
                             "amp": np.zeros(nky * nkx)}, name="spectrum-source")
    smap = LinearColorMapper(palette=Viridis256, low=0, high=1, name="spectrum-mapper")
    p_spec = figure(title="Local spectrum |S| at the pixel",
                    name="spectrum-figure", width=360, height=height,
                    tools="hover,reset,save", x_axis_label="kx (cycles/trace)",
                    y_axis_label="ky (cycles/sample)",
                    tooltips=[("ky", "@ky{0.0000}"), ("kx", "@kx{0.0000}"),
                              ("|S|", "@amp{0.0000}")])
    p_spec.rect("cx", "cy", "w", "h", source=ssrc, line_color=None,
                fill_color={"field": "amp", "transform": smap})
    psrc = ColumnDataSource({"kx": [], "ky": [], "amplitude": [], "rank": []},
                            name="peaks-source")
    p_spec.scatter("kx", "ky", source=psrc, marker="x", size=14, line_color="#ff3030",
                   line_width=3, legend_label="picked peaks")
    vm = ColumnDataSource({"kx": [float(kx[0])], "ky": [float(ky[0])]}, name="voice-marker")
    p_spec.scatter("kx", "ky", source=vm, marker="square", size=12,
                   fill_alpha=0, line_color="#ff9900", line_width=2, legend_label="shown voice")
    legend = p_spec.legend[0]
    p_spec.legend.orientation = "horizontal"
    p_spec.add_layout(legend, "below")
    p_spec.grid.visible = False

    p_sec.js_on_event("tap", CustomJS(code="ipsw9.explorer.selectAt(cb_obj.x, cb_obj.y);"))
    p_voice.js_on_event("tap", CustomJS(code="ipsw9.explorer.selectAt(cb_obj.x, cb_obj.y);"))
    p_spec.js_on_event("tap", CustomJS(code="ipsw9.explorer.voiceAt(cb_obj.x, cb_obj.y);"))
    return {"section": p_sec, "spectrum": p_spec, "voice": p_voice}


def _cells(k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centres and widths of the cells around the (possibly uneven) voices ``k``: edges half-way
    between neighbours, the outer cells as wide as their inner half doubled."""
    if k.size == 1:
        return k.astype(float), np.array([0.02])
    mid = (k[1:] + k[:-1]) / 2
    edges = np.concatenate([[k[0] - (mid[0] - k[0])], mid, [k[-1] + (k[-1] - mid[-1])]])
    return (edges[1:] + edges[:-1]) / 2, np.diff(edges)


def _initial_voice(cube: STCube, peaks: Mapping[str, Any]) -> int:
    """The voice nearest the dominant (rank-0) peak most often: the section's main wavevector.

    Counted on at most about 20 000 pixels (an even subsample of the table).
    """
    nkx = cube.shape[1]
    r0 = np.flatnonzero(np.asarray(peaks["rank"]) == 0)
    r0 = r0[:: max(1, r0.size // 20000)]
    ky, kx = (np.asarray(peaks[c], dtype=float)[r0] for c in ("ky", "kx"))
    ok = np.isfinite(ky) & np.isfinite(kx)
    if not ok.any():
        return 0
    iky = np.abs(ky[ok, None] - cube.ky_cps[None, :]).argmin(axis=1)
    ikx = np.abs(kx[ok, None] - cube.kx_cps[None, :]).argmin(axis=1)
    return int(np.bincount(iky * nkx + ikx, minlength=cube.shape[0] * nkx).argmax())


def _section_stride(shape: tuple[int, int], budget_bytes: float) -> int:
    ny, nx = shape
    # section and classes, float32 each, base64
    return _stride_for(_B64 * 8 * ny * nx, _SECTION_SHARE * budget_bytes, ny, nx) or max(ny, nx)


_DATA_TOKEN = "__ipsw9_explorer_data__"
_HOW_TOKEN = "__ipsw9_explorer_decimation__"


def _page_shell(data: ExplorerData, *, section_stride: int, voice0: int) -> str:
    """The page with its Bokeh plots and controls, the data block and the decimation note left
    as tokens (:func:`_fill`), so one Bokeh build serves every stride tried."""
    nky, nkx = data.cube.shape[:2]
    ky, kx = data.cube.ky_cps, data.cube.kx_cps
    t = section_stride
    voice_init = data.cube.voice(voice0 // nkx, voice0 % nkx)[::t, ::t]
    options = "".join(f'<option value="{i * nkx + j}">ky = {ky[i]:.4f}, kx = {kx[j]:.4f}'
                      "</option>" for i in range(nky) for j in range(nkx))
    m = data.meta
    unit = html.escape(str(m.get("sample_unit", "s")))
    body = f"""
<h1>Local-spectrum explorer (S-transform, chapter 3)</h1>
<p class="note">Click a pixel of the section (or of the voice map) to see its local amplitude
spectrum |S(ky, kx)| on the voice grid, with the peaks picked at that pixel (peaks.parquet)
marked by red crosses. Choose a voice (or click the spectrum) to map that voice's amplitude over
the section. Wavenumbers in cycles/sample (ky) and cycles/trace (kx); one sample is
{float(m.get("sample_interval", 1.0)):g} {unit}, one trace {float(m.get("trace_spacing", 1.0)):g} m.</p>
<div class="controls">
  <label>Selected pixel (sample, trace): <span id="selected-pixel" class="readout"></span></label>
  <label>Voice: <select id="voice">{options}</select></label>
  <span id="selected-voice" class="readout"></span>
  <label><input type="checkbox" id="overlay"> pseudosection (k-means classes) overlay</label>
</div>
<div class="plots">
  <div id="section" class="plot">{{plot:section}}</div>
  <div id="spectrum" class="plot">{{plot:spectrum}}</div>
  <div id="voice-map" class="plot">{{plot:voice}}</div>
</div>
<p class="note" id="decimation">{_HOW_TOKEN}</p>
"""
    figs = _figures(data, section_stride, voice_init, section_stride)
    return page_html("Local-spectrum explorer", body, figs, _DATA_TOKEN, _JS)


def _fill(shell: str, data: ExplorerData, *, mode: str, stride: int, voice0: int,
          kept: np.ndarray | None, peaks: Mapping[str, np.ndarray] | None, how: str) -> str:
    ny, nx = data.section.shape
    nky, nkx = data.cube.shape[:2]
    d: dict[str, Any] = {
        "mode": mode, "ny": ny, "nx": nx, "nky": nky, "nkx": nkx,
        "n_peaks": int(np.max(data.peaks["rank"])) + 1,
        "ky": [float(v) for v in data.cube.ky_cps], "kx": [float(v) for v in data.cube.kx_cps],
        "stride": stride, "kept_ny": _kept(ny, stride), "kept_nx": _kept(nx, stride),
        "initial_voice": voice0, "initial_pixel": [ny // 2, nx // 2],
    }
    if kept is not None:
        d["cube"] = b64_float32(kept)
        d["peaks"] = {k: b64_float32(v) for k, v in peaks.items()}
    return (shell.replace(script_json(_DATA_TOKEN), script_json(d), 1)
            .replace(_HOW_TOKEN, html.escape(how), 1))


def explorer_page(data: ExplorerData, max_mb: float = 20.0) -> tuple[str, Decimation]:
    """Self-contained explorer page within ``max_mb`` MiB, and how the cube was decimated.

    The fixed part (BokehJS, section, pseudosection, controls) is measured on the page shell;
    the stride then follows from :func:`choose_stride` and the finished page is checked against
    the budget (the stride grows until it fits).
    """
    budget = int(max_mb * 2**20)
    ny, nx = data.section.shape
    nky, nkx = data.cube.shape[:2]
    n_peaks = int(np.max(data.peaks["rank"])) + 1
    t = _section_stride((ny, nx), budget)
    voice0 = _initial_voice(data.cube, data.peaks)
    shell = _page_shell(data, section_stride=t, voice0=voice0)
    fixed = len(shell.encode()) + 2000  # + the data block's keys and the decimation note
    stride = choose_stride((nky, nkx, ny, nx), n_peaks, budget, fixed)
    while True:
        kept = decimate_cube(data.cube, stride)
        dec = Decimation(stride=stride, section_stride=t, full_shape=(ny, nx),
                         kept_shape=kept.shape[2:], n_voices=nky * nkx,
                         cube_bytes_full=4 * nky * nkx * ny * nx, cube_bytes_kept=kept.nbytes,
                         budget_bytes=budget)
        page = _fill(shell, data, mode="embedded", stride=stride, voice0=voice0, kept=kept,
                     peaks=peaks_grid(data.peaks, (ny, nx), stride), how=dec.describe())
        size = len(page.encode())
        if size <= budget or stride >= max(ny, nx):
            break
        stride += 1
    if size > budget:
        raise ValueError(f"seismic.explorer.max_mb = {max_mb} MiB is too small for this section")
    return page, Decimation(**{**asdict(dec), "page_bytes": size})


def write_explorer(data: ExplorerData, out: _Path, max_mb: float = 20.0) -> Decimation:
    """Build the embedded explorer and write it (atomically) to ``out``."""
    from ipsw9.io import atomic_path

    page, dec = explorer_page(data, max_mb)
    with atomic_path(out) as tmp:
        Path(tmp).write_text(page, encoding="utf-8")
    return dec


# ------------------------------------------------------------------------------------- server

class _Explorer:
    """Full-resolution state behind the server: cube (read on request), peaks per pixel."""

    def __init__(self, data: ExplorerData, budget_mb: float = 20.0):
        self.data = data
        ny, nx = data.section.shape
        self.shape = (ny, nx)
        g = peaks_grid(data.peaks, (ny, nx), 1)
        self.peaks = {k: v.reshape(ny * nx, -1) for k, v in g.items()}
        self.section_stride = _section_stride((ny, nx), budget_mb * 2**20)
        v0 = _initial_voice(data.cube, data.peaks)
        shell = _page_shell(data, section_stride=self.section_stride, voice0=v0)
        self.page = _fill(shell, data, mode="server", stride=1, voice0=v0, kept=None, peaks=None,
                          how="Served at full resolution from the cube's files by a "
                              "local server (pixels and voices read on request).").encode()

    def pixel(self, y: int, x: int) -> dict[str, Any]:
        ny, nx = self.shape
        if not (0 <= y < ny and 0 <= x < nx):
            raise IndexError(f"pixel ({y}, {x}) outside the {ny} x {nx} section")
        o = y * nx + x
        pk = {k: [float(v) if np.isfinite(v) else None for v in a[o]]
              for k, a in self.peaks.items()}
        return {"y": y, "x": x, "spectrum": b64_float32(self.data.cube.pixel(y, x)),
                "peaks": pk}

    def voice(self, v: int) -> dict[str, Any]:
        nky, nkx = self.data.cube.shape[:2]
        if not 0 <= v < nky * nkx:
            raise IndexError(f"voice {v} outside 0..{nky * nkx - 1}")
        s = self.section_stride
        a = self.data.cube.voice(v // nkx, v % nkx)[::s, ::s]
        return {"v": v, "stride": s, "shape": list(a.shape), "data": b64_float32(a)}


def _handler(ex: _Explorer) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        def log_message(self, fmt: str, *args: Any) -> None:  # quiet unless asked
            if os.environ.get("IPSW9_EXPLORE_VERBOSE"):
                super().log_message(fmt, *args)

        def _send(self, code: int, body: bytes, ctype: str) -> None:
            self.send_response(code)
            self.send_header("Content-Type", ctype)
            self.send_header("Content-Length", str(len(body)))
            self.send_header("Cache-Control", "no-store")
            self.end_headers()
            self.wfile.write(body)

        def do_GET(self) -> None:
            url = urlparse(self.path)
            q = parse_qs(url.query)
            try:
                if url.path in ("/", "/index.html"):
                    self._send(200, ex.page, "text/html; charset=utf-8")
                    return
                if url.path == "/pixel":
                    out = ex.pixel(int(q["y"][0]), int(q["x"][0]))
                elif url.path == "/voice":
                    out = ex.voice(int(q["v"][0]))
                else:
                    self._send(404, b"not found", "text/plain")
                    return
            except (KeyError, ValueError, IndexError) as e:
                self._send(400, str(e).encode(), "text/plain")
                return
            except OSError as e:  # the cube's files changed under the server (a rerun)
                self._send(500, f"cannot read the cube: {e}".encode(), "text/plain")
                return
            self._send(200, json.dumps(out).encode(), "application/json")

    return Handler


def make_server(seismic_dir: str | os.PathLike[str], host: str = "127.0.0.1", port: int = 0
                ) -> HTTPServer:
    """HTTP server for a results folder, bound to a loopback address only (port 0 = any)."""
    if not ipaddress.ip_address(host).is_loopback:
        raise ValueError(f"the explorer server binds to the loopback interface only, not {host}")
    return HTTPServer((host, port), _handler(_Explorer(load_explorer(seismic_dir))))


def serve(seismic_dir: str | os.PathLike[str], host: str = "127.0.0.1", port: int = 8765,
          idle_timeout: float | None = 3600.0, max_requests: int | None = None) -> int:
    """Serve the full-resolution explorer until ``idle_timeout`` seconds pass with no request
    or ``max_requests`` requests were answered (one request at a time)."""
    srv = make_server(seismic_dir, host, port)
    srv.timeout = idle_timeout
    idle = {"hit": False}

    def on_timeout() -> None:
        idle["hit"] = True

    srv.handle_timeout = on_timeout  # type: ignore[method-assign]
    h, p = srv.server_address[:2]
    print(f"explorer: http://{h}:{p}/  (Ctrl-C to stop)", flush=True)
    n = 0
    try:
        while not idle["hit"] and (max_requests is None or n < max_requests):
            srv.handle_request()
            n += 1
    except KeyboardInterrupt:
        pass
    finally:
        srv.server_close()
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m ipsw9.seismic.explore",
        description="Serve the local-spectrum explorer at full resolution from a seismic results "
                    "folder (reads the cube's files on request; binds to 127.0.0.1).")
    ap.add_argument("seismic_dir", help="e.g. results/seismic")
    ap.add_argument("--port", type=int, default=8765)
    ap.add_argument("--host", default="127.0.0.1", help="a loopback address")
    ap.add_argument("--idle-timeout", type=float, default=3600.0,
                    help="stop after this many seconds without a request")
    ap.add_argument("--max-requests", type=int, default=None)
    a = ap.parse_args(argv)
    try:
        return serve(a.seismic_dir, a.host, a.port, a.idle_timeout, a.max_requests)
    except (OSError, ValueError) as e:
        print(f"explorer: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
