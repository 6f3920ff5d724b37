"""The commands README.md shows, extracted so CI can run each one verbatim.

    python .ci/readme_commands.py list        # one command per line, in README order
    python .ci/readme_commands.py files DIR   # write the example config files the README shows

Commands are the lines of ```bash blocks and the inline code spans that start with
``snakemake`` or ``python -m ipsw9.``; the README's first block (the two install-and-run
lines) is run separately by .ci/run, literally.  Example config files are the ```yaml blocks
whose first line is a comment naming the file (``# my.yaml: ...``).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"
FENCE = re.compile(r"^```(\w*)\s*$")
INLINE = re.compile(r"`((?:snakemake|python -m ipsw9\.)[^`]*)`")
STARTS = ("snakemake ", "python -m ipsw9.")


def blocks(text: str) -> list[tuple[str, list[str]]]:
    out, lang, body = [], None, []
    for line in text.splitlines():
        m = FENCE.match(line.strip())
        if m and lang is None:
            lang, body = m.group(1), []
        elif line.strip() == "```" and lang is not None:
            out.append((lang, body))
            lang = None
        elif lang is not None:
            body.append(line)
    return out


def prose(text: str) -> str:
    """README text outside fenced blocks."""
    keep, inside = [], False
    for line in text.splitlines():
        if line.strip().startswith("```"):
            inside = not inside
            continue
        if not inside:
            keep.append(line)
    return "\n".join(keep)


def commands(text: str) -> list[str]:
    found: list[tuple[int, str]] = []
    bash = [b for lang, b in blocks(text) if lang == "bash"]
    for body in bash[1:]:  # bash[0]: the install-and-run lines, run literally by .ci/run
        for line in body:
            cmd = line.split("  #")[0].strip()
            if cmd.startswith(STARTS):
                found.append((text.find(line), cmd))
    flat = prose(text).replace("\n", " ")
    for m in INLINE.finditer(flat):
        cmd = re.sub(r"\s+", " ", m.group(1)).strip()
        found.append((text.find(cmd[:40]), cmd))
    seen, out = set(), []
    for _, cmd in sorted(found, key=lambda t: t[0]):
        if cmd not in seen and cmd.startswith(STARTS) and cmd != "snakemake --cores 2":
            seen.add(cmd)
            out.append(cmd)
    return out


def example_files(text: str) -> dict[str, str]:
    out = {}
    for lang, body in blocks(text):
        if lang == "yaml" and body and (m := re.match(r"#\s*([\w.-]+\.ya?ml)\b", body[0])):
            out[m.group(1)] = "\n".join(body) + "\n"
    return out


def main(argv: list[str]) -> int:
    text = README.read_text(encoding="utf-8")
    if argv[:1] == ["list"]:
        print("\n".join(commands(text)))
    elif argv[:1] == ["files"] and len(argv) == 2:
        for name, body in example_files(text).items():
            Path(argv[1], name).write_text(body)
            print(name)
    else:
        print(__doc__, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
