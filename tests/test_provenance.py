"""Provenance in summary.json: input hashes against hashlib, versions, commit, no timestamps."""

from __future__ import annotations

import hashlib
import json

import pytest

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


def _package(tmp_path, files):
    for name, text in files.items():
        p = tmp_path / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return tmp_path


def test_import_closure_follows_absolute_relative_lazy_and_submodule_imports(tmp_path):
    from ipsw9.provenance import import_closure

    src = _package(tmp_path / "src", {
        "ipsw9/__init__.py": "",
        "ipsw9/io.py": "",
        "ipsw9/unused.py": "",
        "ipsw9/ch/__init__.py": "from . import core\n",
        "ipsw9/ch/core.py": "from ..io import x\n",
        "ipsw9/ch/figures.py": "import numpy\n",
        "ipsw9/ch/lazy.py": "def f():\n    from ipsw9.ch.deep import g\n",
        "ipsw9/ch/deep.py": "",
    })
    script = tmp_path / "s.py"
    script.write_text("import os\nfrom ipsw9.ch import lazy\n")
    got = [p.relative_to(src).as_posix() if p != script else "s.py"
           for p in import_closure(script, src)]
    assert got[0] == "s.py"
    assert sorted(got[1:]) == ["ipsw9/__init__.py", "ipsw9/ch/__init__.py", "ipsw9/ch/core.py",
                               "ipsw9/ch/deep.py", "ipsw9/ch/lazy.py", "ipsw9/io.py"]


@pytest.mark.parametrize("script", ["dinosaurs/summary.py", "footwear/force_control.py",
                                    "seismic/peaks_tile.py", "equity/fit.py",
                                    "reservoir/evaluate.py", "report/build_report.py"])
def test_import_closure_holds_every_module_the_script_really_imports(script):
    """Independent check: import the script (``--help`` stops it after its imports) and compare
    the ipsw9 modules in ``sys.modules`` with the static closure."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    from ipsw9.provenance import import_closure

    root = Path(__file__).resolve().parents[1]
    path = root / "scripts" / script
    probe = (
        "import runpy, sys, json\n"
        f"sys.argv = [{str(path)!r}, '--help']\n"
        "try:\n"
        f"    runpy.run_path({str(path)!r}, run_name='__main__')\n"
        "except SystemExit:\n"
        "    pass\n"
        "mods = [m.__file__ for n, m in list(sys.modules.items())"
        " if (n == 'ipsw9' or n.startswith('ipsw9.')) and getattr(m, '__file__', None)]\n"
        "print('@@' + json.dumps(mods))\n"
    )
    env = {**__import__("os").environ, "PYTHONPATH": str(root / "src")}
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         env=env, check=True).stdout
    loaded = {Path(f).resolve() for f in json.loads(out.split("@@")[-1])}
    static = {p.resolve() for p in import_closure(path, root / "src")}
    assert loaded, "the probe saw no ipsw9 module"
    assert loaded <= static, sorted(str(p) for p in loaded - static)


def test_one_data_kind_label():
    from ipsw9.provenance import data_kind
    from ipsw9.seismic.data import section_kind

    assert (data_kind(True), data_kind(False)) == ("synthetic", "real")
    assert data_kind(False, "data") == "real data" and section_kind(True) == "synthetic section"
