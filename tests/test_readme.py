"""Every command the README shows parses and plans (CI then runs each one for real)."""

from __future__ import annotations

import importlib.util
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("readme_commands", ROOT / ".ci" / "readme_commands.py")
readme_commands = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(readme_commands)
README = (ROOT / "README.md").read_text(encoding="utf-8")
COMMANDS = readme_commands.commands(README)


def test_readme_first_block_is_the_two_install_and_run_lines():
    bash = [b for lang, b in readme_commands.blocks(README) if lang == "bash"]
    assert bash[0] == ['pip install -e . && snakemake --cores 2',
                       'pip install -e ".[test]" && pytest']


def test_every_ready_made_real_data_config_is_a_readme_command():
    shipped = {p.name for p in (ROOT / "config").glob("*.yaml")} - {"config.yaml", "test.yaml"}
    shown = {Path(w).name for c in COMMANDS for w in shlex.split(c) if w.startswith("config/")}
    assert shipped <= shown, f"configs the README does not show: {shipped - shown}"


def test_example_config_files_exist_for_the_commands_that_use_them():
    files = readme_commands.example_files(README)
    for cmd in COMMANDS:
        for w in shlex.split(cmd):
            if w.endswith((".yaml", ".yml")) and not w.startswith("config/"):
                assert w in files, f"{cmd}: the README shows no {w}"


@pytest.mark.slow
@pytest.mark.parametrize("cmd", [c for c in COMMANDS if c.startswith("snakemake ")])
def test_readme_snakemake_command_plans(cmd, tmp_path):
    for name, body in readme_commands.example_files(README).items():
        (tmp_path / name).write_text(body)
    argv = shlex.split(cmd)
    # Same command, dry run, with example files in a scratch folder next to the real ones.
    argv = [a if not (tmp_path / a).exists() else str(tmp_path / a) for a in argv[1:]]
    proc = subprocess.run([sys.executable, "-m", "snakemake", *argv, "-n"], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"{cmd}\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}"
