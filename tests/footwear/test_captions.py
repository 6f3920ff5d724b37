"""Numbers the footwear captions state for the default configuration, recomputed."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from ipsw9.footwear.elastic_block import incompressible_study

ROOT = Path(__file__).resolve().parents[2]


def test_cond_sweep_caption_states_the_default_incompressible_study():
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "footwear.schema.yaml").read_text())
    el = {k: v["default"] for k, v in schema["properties"]["elastic"]["properties"].items()}
    inc = incompressible_study(el["incompressible_nu"], el["incompressible_n"], el["mu"],
                               el["a"], el["b"], el["c"], check_n=el["locking_check_n"])
    text = " ".join((ROOT / "workflow" / "report" / "footwear" / "fig_2_4_cond_sweep.rst")
                    .read_text().split())
    nu = inc["nu"]
    i3, i5 = nu.index(0.3), nu.index(0.4999)
    assert f"from {inc['cond_bbar'][i3]:.1f} at nu = 0.3" in text
    assert f"to {inc['cond_bbar'][i5]:.1f} at nu = 0.4999" in text
    assert f"Q1: {inc['cond_q1'][i5]:.1f} there" in text
    assert f"{el['incompressible_n']} x {el['incompressible_n']} elements" in text
    assert f"error {100 * max(inc['error_bbar']):.2f}% at every nu" in text
    assert f"reaches {100 * inc['error_q1'][i5]:.0f}% at nu = 0.4999" in text
    assert max(inc["cond_bbar"]) / min(inc["cond_bbar"]) == pytest.approx(1.13, abs=0.02)
