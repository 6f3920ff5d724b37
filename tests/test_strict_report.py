"""Captions are rendered strictly and safely: warnings fail the build, raw/include are off."""

from __future__ import annotations

import pytest
from docutils.utils import SystemMessage

from ipsw9.strict_report import patch_snakemake_report


@pytest.fixture()
def publish_parts():
    patch_snakemake_report()
    import snakemake.report as smk_report

    return smk_report.publish_parts


def test_clean_caption_renders(publish_parts):
    html = publish_parts("A caption with \\|r\\| below 0.1 and **bold**.", writer_name="html")["body"]
    assert "|r|" in html and "<strong>bold</strong>" in html


def test_unescaped_substitution_fails_the_build(publish_parts):
    # The bug of issue 11: an unescaped |r| used to render a "Docutils System Messages" block.
    with pytest.raises(SystemMessage):
        publish_parts("Envelope and phase show |r| below 0.1.", writer_name="html")


def test_raw_html_is_refused(publish_parts):
    text = "Caption.\n\n.. raw:: html\n\n   <img src=x onerror=alert(1)>\n"
    with pytest.raises(SystemMessage):
        publish_parts(text, writer_name="html")


def test_file_inclusion_is_refused(publish_parts, tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP-SECRET-CONTENT")
    with pytest.raises(SystemMessage):
        publish_parts(f"Caption.\n\n.. include:: {secret}\n", writer_name="html")


def test_patch_is_idempotent(publish_parts):
    import snakemake.report as smk_report

    patch_snakemake_report()
    assert smk_report.publish_parts is publish_parts
