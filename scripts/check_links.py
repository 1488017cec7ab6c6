#!/usr/bin/env python3
"""Every relative link and every repository path in the project's Markdown files exists.

Checked in each `*.md` file git knows (tracked, or new and not ignored):

- links and images, `[text](target)` and `![alt](target)`: a relative target must exist, relative
  to the file; a `#anchor` on a Markdown target (or alone) must be one of its headings, spelt as
  GitHub spells heading anchors;
- repository paths in code spans (`src/...`, `tests/...`, `docs/...`, ...): relative to the root,
  with `{a,b}` alternatives expanded and `*` globbed. A path with a placeholder segment (`NAME.rs`,
  `TARGET`, `DIR`) or under a directory git ignores (`target/`) is not checked.

    python3 scripts/check_links.py          # from the repository root; exit 1 on a broken link
"""

import glob
import os
import re
import subprocess
import sys

ROOTS = (".cargo", ".ci", "assets", "benches", "docs", "examples", "fuzz", "layouts", "python",
         "screenshots", "scripts", "src", "tests")
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
CODE = re.compile(r"`([^`\n]+)`")
PATH = re.compile(r"(?<![\w./-])((?:%s)/[\w./{},*-]*[\w}*])" % "|".join(re.escape(r) for r in ROOTS))
PLACEHOLDER = re.compile(r"(^|/)[A-Z][A-Z_0-9]+(\.[\w.]+)?(/|$)")
GENERATED = ("target/", "fuzz/target/", "fuzz/artifacts/", "fuzz/coverage/", "fuzz/work/")


def markdown_files():
    out = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard", "*.md"],
                         capture_output=True, text=True, check=True).stdout
    return sorted(set(p for p in out.splitlines() if os.path.isfile(p)))


def anchors(path, cache={}):
    """The heading anchors of a Markdown file, as GitHub makes them."""
    if path not in cache:
        found, seen, fence = set(), {}, False
        for line in open(path, encoding="utf-8"):
            if line.startswith("```"):
                fence = not fence
            m = None if fence else re.match(r"#{1,6}\s+(.*?)\s*#*\s*$", line)
            if m:
                slug = re.sub(r"[^\w\- ]", "", m.group(1).lower().replace("`", "")).replace(" ", "-")
                n = seen.get(slug, 0)
                seen[slug] = n + 1
                found.add(slug if n == 0 else f"{slug}-{n}")
        cache[path] = found
    return cache[path]


def expand(p):
    m = re.search(r"\{([^{}]*)\}", p)
    if not m:
        return [p]
    return [q for alt in m.group(1).split(",") for q in expand(p[:m.start()] + alt + p[m.end():])]


def check_link(md, target):
    if re.match(r"[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
        return None
    path, _, anchor = target.partition("#")
    path = os.path.normpath(os.path.join(os.path.dirname(md), path)) if path else md
    if not os.path.exists(path):
        return f"link to a missing file: {target}"
    if anchor and path.endswith(".md") and anchor not in anchors(path):
        return f"link to a missing heading: {target}"
    return None


def check_path(p):
    p = p.rstrip(".")
    if PLACEHOLDER.search(p) or any((p + "/").startswith(g) for g in GENERATED):
        return None
    missing = [q for q in expand(p) if not (glob.glob(q) if "*" in q else os.path.exists(q))]
    return f"missing path: {', '.join(missing)}" if missing else None


def main():
    errors, files = [], markdown_files()
    for md in files:
        fence = False
        for n, line in enumerate(open(md, encoding="utf-8"), 1):
            if line.startswith("```"):
                fence = not fence
                continue
            problems = [check_link(md, t) for t in LINK.findall(line)] if not fence else []
            for span in CODE.findall(line) if not fence else []:
                problems += [check_path(p) for p in PATH.findall(span)]
            errors += [f"{md}:{n}: {e}" for e in problems if e]
    for e in errors:
        print(e)
    if errors:
        sys.exit(1)
    print(f"links: {len(files)} Markdown files checked, every link and repository path exists")


if __name__ == "__main__":
    main()
