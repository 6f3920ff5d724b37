"""data/sources.yaml and fetching: mirror first, checksums verified, clear errors offline."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest
import yaml

from ipsw9 import datasets as dsm
from ipsw9.config import ConfigError, validate_config

ROOT = Path(__file__).resolve().parents[1]
SCHEMAS = ROOT / "workflow" / "schemas"


def _one_file_source(tmp_path, payload=b"inline crossline samples\n", url="http://127.0.0.1:9/x"):
    sha = hashlib.sha256(payload).hexdigest()
    doc = {"toy": {"kind": "seismic_opendtect_ascii", "description": "toy", "licence": "CC0",
                   "citation": "nobody", "origin": "here",
                   "files": [{"name": "toy.ascii", "url": url, "sha256": sha,
                              "mirror": "seismic/toy.ascii"}]}}
    path = tmp_path / "sources.yaml"
    path.write_text(yaml.safe_dump(doc))
    return dsm.load_sources(path)["toy"], payload


def test_every_dataset_is_complete_and_matches_its_provenance_checksum():
    sources = dsm.load_sources()
    assert {"f3_inline362", "penobscot_xl1155", "poseidon_wells", "french_49_industries",
            "sp500_200_stocks", "masstimate_limbs"} <= set(sources)
    mirror = dsm.default_mirror(ROOT)
    for ds in sources.values():
        assert ds.licence and ds.citation and ds.origin and ds.files
        for f in ds.files:
            assert f.url.startswith("https://")
            assert f.name in f.url.replace("%20", " ") or f.mirror
            if mirror is not None and f.mirror and (mirror / f.mirror).is_file():
                # the mirror's PROVENANCE.md checksums, recomputed
                assert dsm.sha256_of(mirror / f.mirror) == f.sha256, f.name


def test_fetch_copies_from_mirror_and_verifies(tmp_path):
    ds, payload = _one_file_source(tmp_path)
    mirror = tmp_path / "mirror"
    (mirror / "seismic").mkdir(parents=True)
    (mirror / "seismic" / "toy.ascii").write_bytes(payload)
    got = dsm.fetch(ds, tmp_path / "raw", mirror, progress=False)
    assert got == [tmp_path / "raw" / "toy" / "toy.ascii"] and got[0].read_bytes() == payload
    # a second fetch finds it in place (no mirror needed)
    assert dsm.fetch(ds, tmp_path / "raw", None, progress=False) == got


def test_corrupt_mirror_copy_is_refused_and_offline_error_says_what_to_do(tmp_path):
    ds, payload = _one_file_source(tmp_path)
    mirror = tmp_path / "mirror"
    (mirror / "seismic").mkdir(parents=True)
    (mirror / "seismic" / "toy.ascii").write_bytes(payload + b"tampered")
    with pytest.raises(dsm.DatasetError) as err:
        dsm.fetch(ds, tmp_path / "raw", mirror, progress=False)
    msg = str(err.value)
    assert "'toy'" in msg and "wrong SHA-256" in msg and ds.files[0].url in msg
    assert str(tmp_path / "raw" / "toy" / "toy.ascii") in msg and "data.mirror" in msg
    assert not (tmp_path / "raw" / "toy" / "toy.ascii").exists()  # nothing half-fetched


def test_config_names_a_dataset_instead_of_a_path():
    sources = dsm.load_sources()
    cfg = {"run": "f3", "seismic": {"image": "f3_inline362"}}
    used = validate_config(cfg, SCHEMAS, datasets=sources)
    assert cfg["seismic"]["image"] == "data/raw/f3_inline362/export_inline362.ascii"
    assert used["seismic.image"].name == "f3_inline362"


def test_unknown_dataset_or_missing_file_names_the_key_and_the_datasets():
    with pytest.raises(ConfigError, match=r"seismic\.image.*f3_inline363.*f3_inline362"):
        validate_config({"seismic": {"image": "f3_inline363"}}, SCHEMAS,
                        datasets=dsm.load_sources())


@pytest.mark.parametrize("run", ["seismic", "Bad Name", "../up", "a" * 41])
def test_run_names_that_would_collide_or_escape_are_refused(run):
    with pytest.raises(ConfigError, match="config key 'run'"):
        validate_config({"run": run}, SCHEMAS)


def test_cli_fetch_from_mirror(tmp_path, capsys):
    mirror = dsm.default_mirror(ROOT)
    if mirror is None:
        pytest.skip("no local mirror")
    rc = dsm.main(["fetch", "masstimate_limbs", "--raw-dir", str(tmp_path), "--mirror",
                   str(mirror), "--no-progress"])
    assert rc == 0
    assert (tmp_path / "masstimate_limbs" / "dino_comparisons.csv").is_file()
    assert dsm.main(["fetch", "no_such_dataset", "--raw-dir", str(tmp_path)]) == 1
    assert "unknown dataset 'no_such_dataset'" in capsys.readouterr().err
