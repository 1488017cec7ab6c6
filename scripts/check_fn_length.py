#!/usr/bin/env python3
"""No function in `src/` over 100 lines (CODE_STYLE.md, "Functions read as named steps").

A function's length is counted from its `fn` line to its closing brace, both included. Test code
is exempt as `scripts/check_layers.py` exempts it: a file's inline `#[cfg(test)]` modules (from the
attribute to the end of the file, where this crate keeps them) and the files of modules declared
under `#[cfg(test)]` (the test-only scenario `probe`, `optim/tests/`). Braces inside string
and character literals and comments are not counted.

    python3 scripts/check_fn_length.py               # every file of src/; exit 1 on a long one
    python3 scripts/check_fn_length.py --skip src/sim  # all but the simulator
    python3 scripts/check_fn_length.py --max 80      # another limit

Run by `.ci/run` over all of `src/` (issue 34 §3: the simulator's long functions became named
steps, `sim::forward`'s `ForwardPass`, `sim::newton`'s `NewtonIteration`, `ModelBuilder::build`'s
`validate_*` stages).
"""

import argparse
import pathlib
import re
import sys

FN = re.compile(r"^\s*(?:pub(?:\([a-z:]+\))?\s+)?(?:const\s+)?(?:async\s+)?(?:unsafe\s+)?"
                r"(?:extern\s+\"[^\"]*\"\s+)?fn\s+([A-Za-z_][A-Za-z0-9_]*)")
INLINE_MOD = re.compile(r"^\s*(?:pub(?:\([a-z]+\))?\s+)?mod\s+[a-z_0-9]+\s*\{")

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from check_layers import TEST_ATTR, test_only_files  # noqa: E402


def code_only(text: str) -> str:
    """`text` with comments and the contents of string and char literals blanked (newlines kept)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("".join(ch if ch == "\n" else " " for ch in text[i:j]))
            i = j
        elif c == "r" and re.match(r'r#*"', text[i:i + 8]) and not (i and (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'r(#*)"', text[i:])
            end = '"' + m.group(1)
            j = text.find(end, i + len(m.group(0)))
            j = n if j < 0 else j + len(end)
            out.append("".join(ch if ch == "\n" else " " for ch in text[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append("".join(ch if ch == "\n" else " " for ch in text[i:j]))
            i = j
        elif c == "'":
            # a char literal ('x', '\n', '\u{..}') or a lifetime ('a): only the former is blanked
            m = re.match(r"'(?:\\u\{[0-9a-fA-F]+\}|\\.|[^\\'])'", text[i:])
            if m:
                out.append(" " * len(m.group(0)))
                i += len(m.group(0))
            else:
                out.append(c)
                i += 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def long_functions(path: pathlib.Path, limit: int):
    """(name, first line, length) of each function of `path`'s library code over `limit` lines."""
    lines = code_only(path.read_text(encoding="utf-8")).splitlines()
    for k, line in enumerate(lines[:-1]):
        if TEST_ATTR.match(line) and INLINE_MOD.match(lines[k + 1]):
            lines = lines[:k]
            break
    found = []
    k = 0
    while k < len(lines):
        m = FN.match(lines[k])
        if not m:
            k += 1
            continue
        # the body starts at the first `{` after the signature (a `;` first: a declaration)
        depth, start, end = 0, k, None
        opened = False
        for j in range(k, len(lines)):
            for ch in lines[j]:
                if not opened and ch == ";":
                    end = j
                    break
                if ch == "{":
                    depth += 1
                    opened = True
                elif ch == "}" and opened:
                    depth -= 1
                    if depth == 0:
                        end = j
                        break
            if end is not None:
                break
        if end is None:
            break
        length = end - start + 1
        if opened and length > limit:
            found.append((m.group(1), start + 1, length))
        # nested functions are counted inside their parent; go on after the signature line
        k += 1
    return found


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max", type=int, default=100, help="the longest function allowed (lines)")
    ap.add_argument("--skip", action="append", default=[], help="a folder of src/ left out")
    args = ap.parse_args()
    root = pathlib.Path(__file__).resolve().parent.parent
    skip = [pathlib.Path(s) for s in args.skip]
    test_only = {p.relative_to("src") for p in test_only_files(pathlib.Path("src"))}
    bad = []
    for path in sorted((root / "src").rglob("*.rs")):
        rel = path.relative_to(root)
        in_src = rel.relative_to("src")
        under_test = any(d / "mod.rs" in test_only for d in in_src.parents)
        if in_src in test_only or under_test or any(rel.is_relative_to(s) for s in skip):
            continue
        for name, line, length in long_functions(path, args.max):
            bad.append(f"{rel}:{line}: fn {name} is {length} lines (at most {args.max})")
    for b in bad:
        print(b, file=sys.stderr)
    if bad:
        print(f"check_fn_length: {len(bad)} function(s) over {args.max} lines", file=sys.stderr)
        return 1
    print(f"check_fn_length: no function of src/ over {args.max} lines")
    return 0


if __name__ == "__main__":
    sys.exit(main())
