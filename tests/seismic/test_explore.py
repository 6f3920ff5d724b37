"""Local-spectrum explorer: decimation within the budget, the data the page embeds (against the
cube and peaks.parquet read independently), the loopback server, and the page in Chromium."""

from __future__ import annotations

import json
import math
import os
import re
import threading
import time
import urllib.error
import urllib.request

import numpy as np
import pandas as pd
import pytest

from ipsw9.interactive import embedded_data, f32_from_b64
from ipsw9.seismic.explore import (
    choose_stride,
    decimate_cube,
    explorer_page,
    load_explorer,
    make_server,
    peaks_grid,
)
from ipsw9.seismic.stransform import open_cube


def _cube(d):
    return open_cube(d / "cube" / "cube.json")


def test_decimated_cube_holds_the_cubes_values_at_the_kept_pixels(explorer_dir):
    cube = _cube(explorer_dir)
    nky, nkx, ny, nx = cube.shape
    for s in (1, 3, 7):
        kept = decimate_cube(cube, s)
        assert kept.shape == (nky, nkx, math.ceil(ny / s), math.ceil(nx / s))
        for y, x in [(0, 0), (ny - 1, nx - 1), (17, 30)]:
            iy, ix = y // s, x // s  # the kept pixel at or before (y, x)
            np.testing.assert_array_equal(kept[:, :, iy, ix], cube.pixel(iy * s, ix * s))


def test_chosen_stride_is_the_smallest_that_fits():
    shape, n_peaks, fixed = (41, 9, 160, 256), 4, 1.4e6
    per_pixel = 4 / 3 * 4 * (41 * 9 + 3 * n_peaks)

    def size(s):
        return fixed + per_pixel * math.ceil(160 / s) * math.ceil(256 / s)

    for budget_mb in (3, 8, 20, 100):
        budget = budget_mb * 2**20
        s = choose_stride(shape, n_peaks, budget, fixed)
        assert size(s) <= budget
        assert s == 1 or size(s - 1) > budget
    with pytest.raises(ValueError, match=r"explorer\.max_mb"):
        choose_stride(shape, n_peaks, 1e6, fixed)


def test_page_fits_budget_and_embeds_the_cube_and_peaks_at_kept_pixels(explorer_dir):
    data = load_explorer(explorer_dir)
    cube = _cube(explorer_dir)
    nky, nkx, ny, nx = cube.shape
    _, full = explorer_page(data, max_mb=20)
    assert full.stride == 1
    budget_mb = 1.7  # BokehJS alone is ~1.3 MiB: forces decimation
    page, dec = explorer_page(data, max_mb=budget_mb)
    assert dec.stride > 1
    assert len(page.encode()) <= dec.budget_bytes == int(budget_mb * 2**20)
    assert dec.page_bytes == len(page.encode())
    assert re.search(rf"every {dec.stride}(st|nd|rd|th) sample and trace kept", page)

    d = embedded_data(page)
    s = d["stride"]
    assert s == dec.stride and (d["kept_ny"], d["kept_nx"]) == (-(-ny // s), -(-nx // s))
    np.testing.assert_allclose(d["ky"], cube.ky_cps)
    np.testing.assert_allclose(d["kx"], cube.kx_cps)
    emb = f32_from_b64(d["cube"]).reshape(nky, nkx, d["kept_ny"], d["kept_nx"])
    for iy, ix in [(0, 0), (d["kept_ny"] - 1, d["kept_nx"] - 1), (2, 3)]:
        np.testing.assert_array_equal(emb[:, :, iy, ix], cube.pixel(iy * s, ix * s))

    table = pd.read_parquet(explorer_dir / "peaks.parquet")
    n = d["n_peaks"]
    assert n == table["rank"].nunique()
    got = {k: f32_from_b64(v).reshape(d["kept_ny"], d["kept_nx"], n)
           for k, v in d["peaks"].items()}
    for iy, ix in [(1, 2), (d["kept_ny"] - 1, 0)]:
        rows = table[(table.y == iy * s) & (table.x == ix * s)].sort_values("rank")
        for col in ("ky", "kx", "amplitude"):
            np.testing.assert_allclose(got[col][iy, ix], rows[col].to_numpy(), rtol=1e-6)

    with pytest.raises(ValueError, match="max_mb"):
        explorer_page(data, max_mb=0.5)


def test_explorer_reads_the_peaks_as_numpy_columns_without_pandas(explorer_dir):
    """load_explorer holds the peaks as validated numpy columns (no pandas import in the job):
    the same grids as from the DataFrame pandas reads, at every stride."""
    import subprocess
    import sys

    data = load_explorer(explorer_dir)
    assert all(isinstance(v, np.ndarray) for v in data.peaks.values())
    table = pd.read_parquet(explorer_dir / "peaks.parquet")
    ny, nx = data.section.shape
    for s in (1, 2, 5):
        a, b = peaks_grid(data.peaks, (ny, nx), s), peaks_grid(table, (ny, nx), s)
        for k in ("ky", "kx", "amplitude"):
            assert a[k].dtype == b[k].dtype == np.float32
            np.testing.assert_array_equal(a[k], b[k])
    # rows in another order give the same grid (peaks_grid sorts by pixel and rank)
    shuffled = table.sample(frac=1.0, random_state=0)
    np.testing.assert_array_equal(peaks_grid(shuffled, (ny, nx), 3)["ky"],
                                  peaks_grid(data.peaks, (ny, nx), 3)["ky"])
    code = ("import sys\nfrom ipsw9.seismic.explore import load_explorer\n"
            f"d = load_explorer({str(explorer_dir)!r})\nprint('pandas' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False"]


def test_peaks_grid_rejects_a_table_missing_pixels(explorer_dir):
    table = pd.read_parquet(explorer_dir / "peaks.parquet")
    with pytest.raises(ValueError, match="expected"):
        peaks_grid(table[table.y != 4], (40, 56), 2)


@pytest.fixture
def explorer_server(explorer_dir):
    srv = make_server(explorer_dir, "127.0.0.1", 0)
    th = threading.Thread(target=srv.serve_forever, daemon=True)
    th.start()
    try:
        yield f"http://127.0.0.1:{srv.server_address[1]}/"
    finally:
        srv.shutdown()
        srv.server_close()


def _get_json(url):
    with urllib.request.urlopen(url, timeout=10) as r:
        return json.loads(r.read())


def test_server_answers_full_resolution_pixels_and_voices(explorer_dir, explorer_server):
    cube = _cube(explorer_dir)
    nky, nkx, ny, nx = cube.shape
    got = _get_json(explorer_server + "pixel?y=13&x=27")
    np.testing.assert_array_equal(f32_from_b64(got["spectrum"]).reshape(nky, nkx),
                                  cube.pixel(13, 27))
    table = pd.read_parquet(explorer_dir / "peaks.parquet")
    rows = table[(table.y == 13) & (table.x == 27)].sort_values("rank")
    np.testing.assert_allclose(got["peaks"]["ky"], rows["ky"], rtol=1e-6)
    v = 2 * nkx + 1
    voice = _get_json(explorer_server + f"voice?v={v}")
    assert voice["stride"] == 1
    np.testing.assert_array_equal(f32_from_b64(voice["data"]).reshape(ny, nx), cube.voice(2, 1))
    for bad in ("pixel?y=40&x=0", "pixel?y=a&x=0", f"voice?v={nky * nkx}", "pixel?y=1"):
        with pytest.raises(urllib.error.HTTPError) as e:
            urllib.request.urlopen(explorer_server + bad, timeout=10)
        assert e.value.code == 400
    with pytest.raises(urllib.error.HTTPError) as e:
        urllib.request.urlopen(explorer_server + "../etc/passwd", timeout=10)
    assert e.value.code == 404


def test_server_says_when_the_cubes_files_changed_under_it(explorer_dir, tmp_path):
    # The values are read from the files on request: a cube cut short by a rerun is a 500
    # naming the file, not a dropped connection.
    import shutil

    d = tmp_path / "seismic"
    shutil.copytree(explorer_dir, d)
    srv = make_server(d, "127.0.0.1", 0)
    th = threading.Thread(target=srv.serve_forever, daemon=True)
    th.start()
    try:
        url = f"http://127.0.0.1:{srv.server_address[1]}/"
        assert _get_json(url + "voice?v=0")["v"] == 0
        os.truncate(d / "cube" / "cube.npy", 256)
        with pytest.raises(urllib.error.HTTPError) as e:
            urllib.request.urlopen(url + "voice?v=3", timeout=10)
        assert e.value.code == 500
        assert b"cube.npy: truncated" in e.value.read()
    finally:
        srv.shutdown()
        srv.server_close()


def test_server_binds_loopback_only(explorer_dir):
    with pytest.raises(ValueError, match="loopback"):
        make_server(explorer_dir, "0.0.0.0", 0)


# ------------------------------------------------------------------------------ in Chromium

_STATE = """
const s = ipsw9.model('spectrum-source').data, p = ipsw9.model('peaks-source').data;
const v = ipsw9.model('voice-source').data.image[0];
return {pixel: document.getElementById('selected-pixel').textContent,
        amp: Array.from(s.amp), peaks_ky: Array.from(p.ky), voice: Array.from(v),
        voice_shape: v.shape, selected: ipsw9.explorer.voice,
        overlay: ipsw9.model('classes-renderer').visible};
"""


def _shot(browser, element_id, path):
    png = browser.find_element("id", element_id).screenshot_as_png
    path.write_bytes(png)
    return png


def _click_section(browser, dx, dy):
    from selenium.webdriver.common.action_chains import ActionChains

    sec = browser.find_element("id", "section")
    ActionChains(browser).move_to_element_with_offset(sec, dx, dy).click().perform()


def _wait_pixel_change(browser, before, timeout=10):
    deadline = time.time() + timeout
    while time.time() < deadline:
        st = browser.execute_script(_STATE)
        if st["pixel"] != before:
            return st
        time.sleep(0.05)
    raise AssertionError("the click did not change #selected-pixel")


def _check_pixel(st, cube, table, stride=1):
    y, x = (int(v) for v in st["pixel"].split(", "))
    assert y % stride == 0 and x % stride == 0
    np.testing.assert_allclose(st["amp"], cube.pixel(y, x).ravel(), rtol=1e-6)
    rows = table[(table.y == y) & (table.x == x)].sort_values("rank")
    np.testing.assert_allclose(st["peaks_ky"], rows["ky"], rtol=1e-6)
    return y, x


def test_explorer_in_chromium_click_redraws_spectrum_and_voice_selector_changes_map(
        explorer_dir, open_page, tmp_path):
    from selenium.webdriver.support.ui import Select

    cube = _cube(explorer_dir)
    nkx = cube.shape[1]
    table = pd.read_parquet(explorer_dir / "peaks.parquet")
    page, dec = explorer_page(load_explorer(explorer_dir), max_mb=1.7)  # decimated page
    s = dec.stride
    path = tmp_path / "explorer.html"
    path.write_text(page)
    browser = open_page(path.as_uri())
    st0 = browser.execute_script(_STATE)
    _check_pixel(st0, cube, table, s)
    spec0 = _shot(browser, "spectrum", tmp_path / "spectrum_before.png")
    map0 = _shot(browser, "voice-map", tmp_path / "voice_before.png")
    browser.save_screenshot(str(tmp_path / "explorer_before.png"))

    _click_section(browser, -150, -80)  # upper left of the section's centre
    st1 = _wait_pixel_change(browser, st0["pixel"])
    y1, x1 = _check_pixel(st1, cube, table, s)
    y0, x0 = (int(v) for v in st0["pixel"].split(", "))
    assert y1 < y0 and x1 < x0
    time.sleep(0.3)
    assert _shot(browser, "spectrum", tmp_path / "spectrum_after.png") != spec0

    sel = Select(browser.find_element("id", "voice"))
    target = next(i for i in (3 * nkx + 2, 1) if i != st1["selected"])
    sel.select_by_value(str(target))
    deadline = time.time() + 10
    while time.time() < deadline and browser.execute_script(_STATE)["selected"] != target:
        time.sleep(0.05)
    st2 = browser.execute_script(_STATE)
    assert st2["selected"] == target
    kept = cube.voice(target // nkx, target % nkx)[::s, ::s]
    assert list(st2["voice_shape"]) == list(kept.shape)
    np.testing.assert_array_equal(np.asarray(st2["voice"], dtype=np.float32), kept.ravel())
    time.sleep(0.3)
    assert _shot(browser, "voice-map", tmp_path / "voice_after.png") != map0

    assert st2["overlay"] is False
    browser.find_element("id", "overlay").click()
    assert browser.execute_script(_STATE)["overlay"] is True
    browser.save_screenshot(str(tmp_path / "explorer_after.png"))
    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert errors == []


def test_served_explorer_in_chromium_shows_full_resolution_spectra(explorer_dir,
                                                                 explorer_server, open_page,
                                                                 tmp_path):
    cube = _cube(explorer_dir)
    table = pd.read_parquet(explorer_dir / "peaks.parquet")
    browser = open_page(explorer_server)
    st0 = browser.execute_script(_STATE)
    _click_section(browser, 37, 23)
    st1 = _wait_pixel_change(browser, st0["pixel"])
    _check_pixel(st1, cube, table, 1)
    browser.save_screenshot(str(tmp_path / "served_explorer.png"))


def _script(name):
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "scripts" / "seismic" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"seismic_{name}", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_explorer_script_writes_a_page_within_the_budget_without_local_paths(explorer_dir,
                                                                           tmp_path):
    d, out = explorer_dir, tmp_path / "explorer.html"
    assert _script("explorer").main([
        "--params", json.dumps({"max_mb": 1.6}), "--image", str(d / "image.npy"),
        "--meta", str(d / "image.json"), "--classes", str(d / "classes.npy"),
        "--peaks", str(d / "peaks.parquet"), "--cube", str(d / "cube" / "cube.json"),
        "--html", str(out)]) == 0
    page = out.read_text()
    assert out.stat().st_size <= 1.6 * 2**20
    assert embedded_data(page)["stride"] > 1
    assert str(d) not in page and str(tmp_path) not in page


def test_explore_command_serves_on_loopback_and_stops_after_max_requests(explorer_dir):
    import os
    import subprocess
    import sys
    from pathlib import Path

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2] / "src")}
    proc = subprocess.Popen([sys.executable, "-m", "ipsw9.seismic.explore", str(explorer_dir),
                             "--port", "0", "--max-requests", "2", "--idle-timeout", "60"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        line = proc.stdout.readline()
        url = re.search(r"http://127\.0\.0\.1:\d+/", line).group(0)
        with urllib.request.urlopen(url, timeout=10) as r:
            assert b'id="selected-pixel"' in r.read()
        got = _get_json(url + "pixel?y=0&x=0")
        np.testing.assert_array_equal(f32_from_b64(got["spectrum"]),
                                      _cube(explorer_dir).pixel(0, 0).ravel())
        assert proc.wait(timeout=20) == 0  # bounded: exits after its two requests
    finally:
        if proc.poll() is None:
            proc.kill()
    bad = subprocess.run([sys.executable, "-m", "ipsw9.seismic.explore", str(explorer_dir),
                          "--host", "0.0.0.0"], capture_output=True, text=True, env=env,
                         timeout=60)
    assert bad.returncode == 2 and "loopback" in bad.stderr


def test_page_opens_on_the_voice_of_the_most_frequent_dominant_peak(explorer_dir):
    data = load_explorer(explorer_dir)
    cube = _cube(explorer_dir)
    nkx = cube.shape[1]
    top = pd.read_parquet(explorer_dir / "peaks.parquet").query("rank == 0")
    voice = [int(np.abs(cube.ky_cps - a).argmin()) * nkx + int(np.abs(cube.kx_cps - b).argmin())
             for a, b in zip(top["ky"], top["kx"])]
    d = embedded_data(explorer_page(data, max_mb=20)[0])
    counts = pd.Series(voice).value_counts()
    assert counts.get(d["initial_voice"], 0) == counts.max()
