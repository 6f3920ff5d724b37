"""Provenance in summary.json: input hashes against hashlib, versions, commit, no timestamps."""

from __future__ import annotations

import hashlib
import json

from ipsw9.provenance import git_commit, package_versions, sha256_file, write_summary


def test_sha256_matches_hashlib_across_chunk_boundaries(tmp_path):
    data = bytes(range(256)) * 5000  # 1.28 MB: several 64 KiB chunks
    f = tmp_path / "blob.bin"
    f.write_bytes(data)
    assert sha256_file(f, chunk_bytes=1 << 16) == hashlib.sha256(data).hexdigest()


def test_summary_records_inputs_config_versions_and_is_reproducible(tmp_path):
    inp = tmp_path / "in.csv"
    inp.write_text("a,b\n1,2\n")
    kw = dict(chapter="dinosaurs", inputs=[inp], config={"seed": 1}, synthetic=True)
    a = write_summary(tmp_path / "a.json", {"slope": 1.5}, **kw)
    b = write_summary(tmp_path / "b.json", {"slope": 1.5}, **kw)
    assert a.read_bytes() == b.read_bytes()
    doc = json.loads(a.read_text())
    assert doc["data"] == "synthetic"
    assert doc["headline"] == {"slope": 1.5}
    assert doc["provenance"]["inputs"] == {str(inp): hashlib.sha256(inp.read_bytes()).hexdigest()}
    assert doc["provenance"]["config"] == {"seed": 1}
    assert doc["provenance"]["packages"]["numpy"] == package_versions(["numpy"])["numpy"]


def test_git_commit_outside_a_repository_is_none(tmp_path):
    assert git_commit(tmp_path) is None


def test_code_digest_changes_with_content_and_not_with_order(tmp_path):
    from ipsw9.provenance import code_digest

    a, b = tmp_path / "a.py", tmp_path / "b.py"
    a.write_text("x = 1\n")
    b.write_text("y = 2\n")
    d = code_digest([a, b])
    assert d == code_digest([b, a])
    b.write_text("y = 3\n")
    assert code_digest([a, b]) != d
