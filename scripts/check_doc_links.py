#!/usr/bin/env python3
"""Checks every relative Markdown link in the repository's *.md files: `](path)` must name an
existing file or folder and `](path#anchor)` / `](#anchor)` a heading of that file (GitHub's
slugs: lower case, punctuation but - and _ dropped, spaces to -, repeats numbered -1, -2).
usage: scripts/check_doc_links.py   (from the repository root; exit 1 naming each broken link)"""
import os
import re
import subprocess
import sys

LINK = re.compile(r"\]\(([^)\s]+)\)")


def slugs(path):
    out, seen, fence = set(), {}, False
    for line in open(path, encoding="utf-8"):
        if line.lstrip().startswith("```"):
            fence = not fence
        if fence or not re.match(r"#{1,6} ", line):
            continue
        text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", line.lstrip("#").strip())
        s = re.sub(r"[^\w\- ]", "", text.lower().replace("`", "")).replace(" ", "-")
        n = seen.get(s, 0)
        seen[s] = n + 1
        out.add(s if n == 0 else f"{s}-{n}")
    return out


def main():
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "*.md"],
                           capture_output=True, text=True, check=True).stdout.split()
    bad = 0
    for md in files:
        if not os.path.exists(md) or md.startswith(("tests/fuzz/", "third_party/")):
            continue
        text = open(md, encoding="utf-8").read()
        text = re.sub(r"```.*?```", "", text, flags=re.S)
        for target in LINK.findall(text):
            if re.match(r"[a-z]+:", target):
                continue
            path, _, anchor = target.partition("#")
            dest = os.path.normpath(os.path.join(os.path.dirname(md), path)) if path else md
            if not os.path.exists(dest):
                print(f"{md}: {target}: no such file"); bad += 1
            elif anchor and dest.endswith(".md") and anchor not in slugs(dest):
                print(f"{md}: {target}: no heading #{anchor}"); bad += 1
    print(f"{bad} broken link(s)" if bad else "all relative links resolve")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
