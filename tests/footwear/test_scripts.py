"""The chapter's thin CLI steps on tiny inputs: validated inputs, declared outputs, no debris."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ipsw9.footwear.stewart import POSE
from ipsw9.footwear.tables import FORCE_SCHEMA, STEWART_SCHEMA, read_path
from ipsw9.io import read_table

GEOMETRY = {"base_radius": 0.40, "platform_radius": 0.25, "base_half_angle_deg": 12.0,
            "platform_half_angle_deg": 8.0, "neutral_height": 0.55}
PATH_PARAMS = {"duration_s": 0.25, "samples": 21, "amplitude": 1.0, "heel_toe_length": 0.2}
ELASTIC = {"n": 8, "lam": 1.0, "mu": 0.5, "a": 0.5, "b": 0.5, "c": 0.5,
           "convergence_grids": [8, 16, 32], "fe_grids": [8, 16], "readings_n": 8,
           "incompressible_nu": [0.3, 0.4999], "incompressible_n": 8, "locking_check_n": 8}


@pytest.fixture()
def human_path(tmp_path: Path, run_script) -> Path:
    out = tmp_path / "path.parquet"
    assert run_script("footwear/simulate.py", *["--params", json.dumps(PATH_PARAMS), "--table",
                                     str(out), "--truth", str(tmp_path / "truth.json")]) == 0
    return out


def test_generator_writes_a_valid_path_and_its_truth(human_path: Path):
    df = read_path(human_path)
    assert len(df) == 21 and list(df.columns) == ["t", *POSE]
    assert df["t"].iloc[-1] == pytest.approx(0.25)
    truth = json.loads((human_path.parent / "truth.json").read_text())
    assert truth["parameters"] == PATH_PARAMS


def test_bad_path_files_name_file_row_and_column(tmp_path: Path, human_path: Path):
    df = pd.read_parquet(human_path)
    bad = df.copy()
    bad.loc[5, "t"] = bad.loc[3, "t"]
    f = tmp_path / "bad_t.csv"
    bad.to_csv(f, index=False)
    with pytest.raises(ValueError, match=r"bad_t\.csv: column 't', row \d+"):
        read_path(f)
    bad = df.copy()
    bad["pitch"] = bad["pitch"].astype(object)
    bad.loc[7, "pitch"] = "steep"
    f = tmp_path / "bad_pitch.csv"
    bad.to_csv(f, index=False)
    with pytest.raises(ValueError, match=r"bad_pitch\.csv: column 'pitch', row 8"):
        read_path(f)
    with pytest.raises(ValueError, match="column 'yaw'"):
        df.drop(columns="yaw").to_csv(tmp_path / "no_yaw.csv", index=False)
        read_path(tmp_path / "no_yaw.csv")


def test_stewart_step_outputs(tmp_path: Path, human_path: Path, run_script):
    params = {"geometry": GEOMETRY, "origins": [[0, 0], [0.05, 0], [0, 0.05]], "waypoints": 5,
              "steps_per_segment": 6, "inverse_check_poses": 20, "seed": 1,
              "waypoint_sweep": [5, 9]}
    out, js = tmp_path / "st.parquet", tmp_path / "st.json"
    assert run_script("footwear/stewart_paths.py", *["--params", json.dumps(params), "--path",
                                          str(human_path), "--table", str(out),
                                          "--json", str(js)]) == 0
    df = read_table(out, STEWART_SCHEMA)
    assert set(df["origin"]) == {"central", "origin_1", "origin_2"}
    doc = json.loads(js.read_text())
    assert doc["fk_ik_max_error"] < 1e-10
    d = [r["max_origin_difference_mm"] for r in doc["waypoint_density"]]
    assert d[1] < d[0]                                   # denser waypoints, smaller effect


def test_force_step_outputs_and_leaves_nothing_on_bad_input(tmp_path: Path, human_path: Path,
                                                             run_script):
    params = {"friction": 0.3, "k_normal": 2e5, "nx": 4, "ny": 2, "samples": 15,
              "probe_points": [0.5], "probe_step_mm": 0.1,
              "newton_offset": [1, -1, 0.5, 0.3, -0.3, 0.3], "newton_tol": 1e-3,
              "newton_max_iter": 5, "knots": [2, 2, 3, 2, 3, 2], "start_sigma": 1.0,
              "max_runs": 20, "optimisers": ["nelder-mead"], "error_levels": [0.1],
              "seed": 0, "friction_sweep": [0.1, 1.0]}
    out, js = tmp_path / "fc.parquet", tmp_path / "fc.json"
    elastic = tmp_path / "elastic_block.json"
    elastic.write_text(json.dumps({"shear_to_compression_stiffness": 0.2}))
    args = ["--params", json.dumps(params), "--elastic", str(elastic),
            "--table", str(out), "--json", str(js)]
    assert run_script("footwear/force_control.py", *[*args, "--path", str(human_path)]) == 0
    df = read_table(out, FORCE_SCHEMA)
    assert set(df["study"]) == {"run", "probe", "newton", "optimiser", "friction_sweep"}
    doc = json.loads(js.read_text())
    assert doc["cases"]["no_slip"]["probes"][0]["irreversibility_max_percent"] == 0.0
    assert doc["shear_ratio_from_elastic_block"] == 0.2  # read from the elastic block's output
    sweep = doc["friction_sweep"]
    assert sweep[0]["mean_slipping_fraction"] >= sweep[1]["mean_slipping_fraction"]
    bad = pd.read_parquet(human_path)
    bad.loc[2, "x"] = np.inf
    f = tmp_path / "bad.parquet"
    bad.to_parquet(f)
    out2 = tmp_path / "fc2.parquet"
    with pytest.raises(ValueError, match="column 'x'"):
        run_script("footwear/force_control.py", *[*args[:-4], "--table", str(out2), "--json",
                                       str(tmp_path / "fc2.json"), "--path", str(f)])
    assert not out2.exists() and not list(tmp_path.glob(".fc2*"))


def test_elastic_block_output_is_byte_identical_and_timings_go_apart(tmp_path: Path, run_script):
    # issue #13 item 10: elastic_block.json carries no wall-clock time, so two runs write the
    # same bytes; the seconds live in the timing file
    outs = []
    for k in range(2):
        js, tm = tmp_path / f"e{k}.json", tmp_path / f"t{k}.json"
        assert run_script("footwear/elastic_block.py", *["--params", json.dumps(ELASTIC), "--json",
                                              str(js), "--timing", str(tm)]) == 0
        outs.append(js.read_bytes())
        timing = json.loads(tm.read_text())
        assert timing["seconds_total"] > 0
        assert len(timing["grid_convergence"]["seconds"]) == 3
    assert outs[0] == outs[1]
    assert b"seconds" not in outs[0]
    doc = json.loads(outs[0])
    assert doc["parameters"] == ELASTIC
    inc = doc["incompressible"]
    assert inc["nu"] == [0.3, 0.4999] and len(inc["cond_bbar"]) == 2


def test_stewart_and_force_steps_write_the_same_bytes_twice(tmp_path: Path, human_path: Path,
                                                            run_script):
    # issue #13 item 10: no timing or other run-to-run noise in the chapter's outputs
    params = {"geometry": GEOMETRY, "origins": [[0, 0], [0.05, 0]], "waypoints": 4,
              "steps_per_segment": 4, "inverse_check_poses": 5, "seed": 1,
              "waypoint_sweep": [4, 7]}
    force = {"friction": 0.3, "k_normal": 2e5, "nx": 3, "ny": 2, "samples": 11,
             "probe_points": [0.5], "probe_step_mm": 0.1,
             "newton_offset": [1, -1, 0.5, 0.3, -0.3, 0.3], "newton_tol": 1e-3,
             "newton_max_iter": 3, "knots": [2, 2, 3, 2, 3, 2], "start_sigma": 1.0,
             "max_runs": 12, "optimisers": ["powell"], "error_levels": [0.1], "seed": 0,
             "friction_sweep": [0.3]}
    elastic = tmp_path / "elastic_block.json"
    elastic.write_text(json.dumps({"shear_to_compression_stiffness": 0.2}))
    written = []
    for k in range(2):
        outs = [tmp_path / f"{name}{k}" for name in ("st.parquet", "st.json", "fc.parquet",
                                                     "fc.json")]
        assert run_script("footwear/stewart_paths.py", *["--params", json.dumps(params), "--path",
                                              str(human_path), "--table", str(outs[0]),
                                              "--json", str(outs[1])]) == 0
        assert run_script("footwear/force_control.py", *["--params", json.dumps(force), "--path",
                                              str(human_path), "--elastic", str(elastic),
                                              "--table", str(outs[2]),
                                              "--json", str(outs[3])]) == 0
        written.append([p.read_bytes() for p in outs])
    assert written[0] == written[1]
