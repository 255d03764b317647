#!/usr/bin/env python3
"""Checks that no function under src/ is longer than 80 lines without a written reason.

Usage: scripts/long_functions.py [--list] [SOURCE_DIR]   (SOURCE_DIR: default src/ of this repository)

A function's length counts its lines from the line of its body's '{' to its closing '}'.
A function above the limit passes when one of the 12 lines above its definition (or a line of
its signature) holds a comment with the words "80 lines" that says why it is long (for example
a CLI option list read in one place). Functions named in PENDING pass too (see there).

Exit status: 0 when every long function has a reason, 1 with the offenders listed (one
"LINES PATH:LINE NAME" per line) when some have none, 2 for a bad argument.
--list prints every function above the limit, with or without a reason.

The parser is a brace matcher, not a C++ front end: strings, character literals, raw strings
and comments are blanked first; a block is a function when the text before its '{' (since
the last ';', '{' or '}') ends with ')' [const] [noexcept] [override] [-> T] and is not a
control statement; only blocks whose enclosing blocks are namespaces, classes, structs,
unions, enums or extern blocks count (lambdas and local blocks belong to their function).
"""

import os
import re
import sys

LIMIT = 80
REASON_WINDOW = 12  # lines above a definition searched for the reason comment
REASON_WORDS = "80 lines"

# Long functions in files under other work at present, to be split there; each name passes
# wherever it is defined. Remove a name once its function is within the limit.
PENDING = set()

SCOPE_HEAD = re.compile(r"\b(namespace|struct|class|enum|union)\b[^()]*$")
FUNCTION_HEAD = re.compile(r"\)\s*(const)?\s*(noexcept)?\s*(override)?\s*(->[^()]*)?$")
CONTROL = re.compile(r"\b(if|for|while|switch|catch)\s*\(")
NAME = re.compile(r"([A-Za-z_~][\w:~<>]*)\s*\(")


def blank_literals(text):
    """The text with comments, strings and character literals emptied, line breaks kept."""

    def keep_lines(m):
        return "\n" * m.group(0).count("\n")

    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r"/\*.*?\*/", keep_lines, text, flags=re.S)
    text = re.sub(r'R"(\w*)\((.*?)\)\1"', lambda m: '""' + keep_lines(m), text, flags=re.S)
    text = re.sub(r'"(\\.|[^"\\\n])*"', '""', text)
    text = re.sub(r"'(\\.|[^'\\\n])*'", "''", text)
    return text


def block_kind(head, enclosing):
    """'scope', 'func' (a function at namespace or class level) or 'other' for a block's head."""
    h = " ".join(head.split())
    if SCOPE_HEAD.search(h) or h.startswith("extern"):
        return "scope"
    if not FUNCTION_HEAD.search(h):
        return "other"
    before_paren = h[: h.find("(") + 1] if "(" in h else h
    first_word = h.split(")")[0].strip().split("(")[0].strip()
    if re.match(r"^(if|for|while|switch|catch|else if)\b", first_word + " ") or CONTROL.search(before_paren):
        return "other"
    return "func" if all(kind == "scope" for kind, _, _ in enclosing) else "other"


def long_functions(path):
    """(lines, line of the definition, name, has a reason) for each function above LIMIT in path."""
    with open(path, errors="replace") as f:
        raw = f.read()
    raw_lines = raw.split("\n")
    text = blank_literals(raw)
    found = []
    stack = []  # (kind, offset of '{', head)
    last = 0  # where the current head starts
    for i, c in enumerate(text):
        if c == "{":
            head = text[last:i]
            stack.append((block_kind(head, stack), i, head))
            last = i + 1
        elif c == "}":
            if stack:
                kind, start, head = stack.pop()
                if kind == "func":
                    first = text.count("\n", 0, start) + 1
                    end = text.count("\n", 0, i) + 1
                    lines = end - first + 1
                    if lines > LIMIT:
                        names = NAME.findall(" ".join(head.split()))
                        name = names[0] if names else "?"
                        # The definition starts at its head's first line (a signature may span
                        # several); the reason is looked for above it and in the head.
                        head_start = start - len(head) + (len(head) - len(head.lstrip()))
                        defined = text.count("\n", 0, head_start) + 1
                        window = raw_lines[max(0, defined - REASON_WINDOW - 1) : first]
                        reason = any(REASON_WORDS in line for line in window)
                        found.append((lines, defined, name, reason))
            last = i + 1
        elif c == ";":
            last = i + 1
    return found


def main(argv):
    args = [a for a in argv if a != "--list"]
    list_all = len(args) != len(argv)
    if len(args) > 1 or any(a.startswith("-") for a in args):
        print("usage: long_functions.py [--list] [SOURCE_DIR]", file=sys.stderr)
        return 2
    root = args[0] if args else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src")
    if not os.path.isdir(root):
        print(f"long_functions.py: {root}: not a directory", file=sys.stderr)
        return 2
    base = os.path.dirname(os.path.abspath(root))  # paths printed from there: src/...
    rows = []
    for directory, _, files in os.walk(root):
        for name in sorted(files):
            if name.endswith((".cpp", ".hpp")):
                path = os.path.join(directory, name)
                for lines, line, fname, reason in long_functions(path):
                    pending = fname.split("::")[-1] in PENDING
                    rows.append((lines, os.path.relpath(path, base), line, fname, reason, pending))
    rows.sort(key=lambda r: (-r[0], r[1], r[2]))
    offenders = [r for r in rows if not r[4] and not r[5]]
    for lines, path, line, fname, reason, pending in rows if list_all else offenders:
        note = " (reason given)" if reason else " (pending)" if pending else ""
        print(f"{lines:4d} {path}:{line} {fname}{note}")
    if offenders:
        print(f"{len(offenders)} function(s) above {LIMIT} lines without a reason: split them into "
              f"named helpers, or say why in a comment with the words '{REASON_WORDS}' within "
              f"{REASON_WINDOW} lines above the definition", file=sys.stderr)
        return 1
    if list_all:
        print(f"{len(rows)} function(s) above {LIMIT} lines, none without a reason")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
