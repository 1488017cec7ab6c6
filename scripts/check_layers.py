#!/usr/bin/env python3
"""The crate's layering, checked (ARCHITECTURE.md, "What may import what").

Every `crate::MODULE` path in a top-level module's library code must name a module that
ARCHITECTURE.md's table lets it import. Test code is exempt: the `#[cfg(test)]` modules of a file
(from the attribute to the end of the file, where this crate keeps them) and the files of modules
declared under `#[cfg(test)]` (such as the test-only scenario `probe`).

    python3 scripts/check_layers.py          # from the repository root; exit 1 on a violation
"""

import pathlib
import re
import sys

# Each module and what of the crate it may import (the layers, lowest first).
ALLOWED = {
    "fs": set(),
    "one_line": set(),
    "sim": set(),
    "optim": set(),
    "morph": {"fs"},
    "task": {"fs", "one_line", "sim", "optim", "morph"},
    "net": {"fs", "one_line", "morph", "task"},
    "report": {"fs", "one_line", "morph", "task"},
    "train": {"fs", "one_line", "morph", "task", "net", "report"},
    "experiment": {"fs", "one_line", "morph", "task", "net", "report", "train"},
    "record": {"fs", "one_line", "sim", "morph", "task"},
    "studio": {
        "fs", "one_line", "sim", "optim", "morph", "task", "net", "report", "train",
        "experiment", "record",
    },
    "cli": {
        "fs", "one_line", "sim", "optim", "morph", "task", "net", "report", "train",
        "experiment", "record", "studio",
    },
}

CRATE_PATH = re.compile(r"\bcrate::([a-z_]+)")
CRATE_GROUP = re.compile(r"\bcrate::\{([^}]*)")
GROUP_HEAD = re.compile(r"(?:^|,)\s*([a-z_]+)")
TEST_ATTR = re.compile(r"^\s*#\[cfg\(test\)\]\s*$")
MOD_DECL = re.compile(r"^\s*(?:pub(?:\([a-z]+\))?\s+)?mod\s+([a-z_0-9]+)\s*;")


def test_only_files(src: pathlib.Path) -> set:
    """Files of modules declared right after a `#[cfg(test)]` line (`mod x;` -> x.rs, x/)."""
    skipped = set()
    for path in src.rglob("*.rs"):
        lines = path.read_text(encoding="utf-8").splitlines()
        for i, line in enumerate(lines[:-1]):
            m = MOD_DECL.match(lines[i + 1])
            if TEST_ATTR.match(line) and m:
                base = path.parent if path.name in ("mod.rs", "lib.rs") else path.with_suffix("")
                skipped.add(base / f"{m.group(1)}.rs")
                skipped.add(base / m.group(1) / "mod.rs")
    return skipped


def library_lines(path: pathlib.Path):
    """The lines of `path` before its first `#[cfg(test)]` module, numbered from 1."""
    lines = path.read_text(encoding="utf-8").splitlines()
    for i, line in enumerate(lines):
        if TEST_ATTR.match(line) and i + 1 < len(lines) and "mod " in lines[i + 1]:
            return
        yield i + 1, line


def top_module(src: pathlib.Path, path: pathlib.Path) -> str:
    """The top-level module a source file belongs to (`src/sim/joint/x.rs` -> `sim`)."""
    first = path.relative_to(src).parts[0]
    return first[:-3] if first.endswith(".rs") else first


def main() -> int:
    src = pathlib.Path("src")
    skipped = test_only_files(src)
    errors = []
    for path in sorted(src.rglob("*.rs")):
        module = top_module(src, path)
        if path in skipped or module not in ALLOWED:
            continue
        for number, line in library_lines(path):
            code = line.split("//", 1)[0]
            used_names = CRATE_PATH.findall(code)
            for group in CRATE_GROUP.findall(code):
                used_names += GROUP_HEAD.findall(group)
            for used in used_names:
                if used != module and used not in ALLOWED[module]:
                    errors.append(
                        f"{path}:{number}: `{module}` may not import `crate::{used}` "
                        "(ARCHITECTURE.md, \"What may import what\")"
                    )
    for e in errors:
        print(e, file=sys.stderr)
    if not errors:
        print(f"layers: {len(ALLOWED)} modules checked, no import against ARCHITECTURE.md")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
