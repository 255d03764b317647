"""docs/python.md's call table states the module's signatures: every call it lists exists, with
the same parameter names in the same order and the same defaults (a parameter renamed or a
default changed in the bindings without the page fails here). A listing that ends in "..."
states the first parameters only; "(...)" names the call alone."""
import ast
import pathlib
import re

import baresa

DOC = pathlib.Path(__file__).resolve().parents[2] / "docs" / "python.md"


def split_top(text):
    """Splits at the commas outside brackets and quotes."""
    parts, depth, quote, cur = [], 0, None, ""
    for c in text:
        if quote:
            quote = None if c == quote else quote
        elif c in "'\"":
            quote = c
        elif c in "([{":
            depth += 1
        elif c in ")]}":
            depth -= 1
        elif c == "," and depth == 0:
            parts.append(cur.strip())
            cur = ""
            continue
        cur += c
    if cur.strip():
        parts.append(cur.strip())
    return parts


def literal(text):
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def doc_calls():
    """(owner, name, params, complete) for each call of the table's first column; params are
    (name, default text or None); `owner` is the class a ".method" row continues."""
    calls, owner = [], None
    for line in DOC.read_text().splitlines():
        if not line.startswith("| `"):
            continue
        first = line.split("|")[1]
        for call in re.findall(r"`([^`]+)`", first):
            m = re.fullmatch(r"(\.?)([A-Za-z_][\w.]*)\((.*)\)", call)
            if not m:
                continue
            dot, name, args = m.groups()
            if dot:
                cls, fn = owner, name
            elif "." in name:
                cls, fn = name.split(".", 1)
                owner = cls
            elif isinstance(getattr(baresa, name, None), type):
                cls, fn = name, "__init__"
                owner = name
            else:
                cls, fn = None, name
            params = []
            complete = True
            for p in split_top(args):
                if p == "...":
                    complete = False
                    break
                key, _, default = p.partition("=")
                params.append((key.strip(), default.strip() or None))
            calls.append((cls, fn, params, complete, call))
    return calls


def signatures(obj, name):
    """Every overload's params [(name, default text or None)] from the pybind11 docstring."""
    sigs = []
    for line in (obj.__doc__ or "").splitlines():
        m = re.match(r"(?:\d+\. )?" + re.escape(name) + r"\((.*)\) -> ", line)
        if not m:
            continue
        params = []
        for p in split_top(m.group(1)):
            key, _, rest = p.partition(":")
            if key.strip() in ("self", "*args", "**kwargs"):
                continue
            _, _, default = rest.partition("=")
            params.append((key.strip(), default.strip() or None))
        sigs.append(params)
    return sigs


def agrees(documented, actual, complete):
    if complete and len(documented) != len(actual):
        return False
    if len(documented) > len(actual):
        return False
    for (dn, dd), (an, ad) in zip(documented, actual):
        if dn != an or (dd is None) != (ad is None):
            return False
        if dd is not None and literal(dd) != literal(ad):
            return False
    return True


def test_python_md_signatures_are_the_modules():
    calls = doc_calls()
    assert len(calls) >= 20
    wrong = []
    for cls, fn, params, complete, text in calls:
        owner = getattr(baresa, cls) if cls else baresa
        obj = getattr(owner, fn, None)
        if obj is None:
            wrong.append(f"{text}: baresa has no {cls + '.' if cls else ''}{fn}")
            continue
        if not params and not complete:  # "(...)": the name only
            continue
        sigs = signatures(obj, fn)
        assert sigs, f"{text}: no signature in the docstring of {fn}"
        if not any(agrees(params, s, complete) for s in sigs):
            shown = " | ".join(", ".join(n + (f"={d}" if d else "") for n, d in s) for s in sigs)
            wrong.append(f"{text}: the module's is ({shown})")
    assert not wrong, "docs/python.md differs from the module:\n  " + "\n  ".join(wrong)
