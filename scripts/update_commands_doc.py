#!/usr/bin/env python3
"""Rewrites the "## Commands" part of docs/commands.md from the binary's --help texts
(tests/core/test_cli.cpp checks that they agree byte for byte). Most commands print their
section of docs/commands.md (embedded at build time: edit the page, not the source); this
script carries the text of the commands whose usage is still written in their source.

usage: scripts/update_commands_doc.py [path/to/baresa]   (default: build/baresa)
"""
import pathlib
import subprocess
import sys

root = pathlib.Path(__file__).resolve().parent.parent
binary = sys.argv[1] if len(sys.argv) > 1 else str(root / "build" / "baresa")
doc = root / "docs" / "commands.md"
overview = subprocess.run([binary, "--help"], capture_output=True, text=True, check=True).stdout
names = [line.split()[0] for line in overview.split("commands:", 1)[1].splitlines() if line.startswith("  ")]
text = doc.read_text()
head = text[: text.index("\n## Commands\n")] + "\n## Commands\n"
for name in names:
    usage = subprocess.run([binary, name, "--help"], capture_output=True, text=True, check=True).stdout
    head += f"\n### baresa {name}\n\n```text\n{usage.rstrip(chr(10))}\n```\n"
doc.write_text(head)
print(f"{doc}: {len(names)} commands")
