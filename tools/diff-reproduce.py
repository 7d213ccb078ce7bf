#!/usr/bin/env python3
"""Compare two `cargo xtask reproduce` output folders number by number.

    tools/diff-reproduce.py OLD NEW [--only EXPERIMENT ...] [--ignore GLOB ...]

Every file of both folders is compared byte for byte; a file that differs is compared again by
content: JSON structurally (floats exactly, as the writers print them round-trip), CSV by rows
and columns, anything else by lines. What a run cannot repeat is left out: wall times
(keys or columns named *wall*, *_ms, *seconds*, *elapsed*), the git revision, the fixtures'
fingerprint, and the HTML index. Prints one line per file that differs, with the first
differences, and exits 1 if any did (0 when every number is bit-identical).
"""

import argparse
import csv
import fnmatch
import io
import json
import re
import sys
from pathlib import Path

VOLATILE = re.compile(r"wall|_ms$|^ms$|\(ms\)|seconds|elapsed|revision|fingerprint", re.I)
DEFAULT_IGNORED = ["index.html", "*/index.html"]
SHOWN = 5


def json_diffs(a, b, path=""):
    """Paths where two JSON values differ, volatile keys left out."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            if VOLATILE.search(k):
                continue
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'new' if k in b else 'old'}")
            else:
                out += json_diffs(a[k], b[k], f"{path}.{k}")
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: {len(a)} entries vs {len(b)}"]
        out = []
        for i, (x, y) in enumerate(zip(a, b)):
            out += json_diffs(x, y, f"{path}[{i}]")
        return out
    # NaN is written as null; bools and numbers are not mixed by the writers.
    if type(a) is not type(b) or a != b:
        return [f"{path}: {a!r} vs {b!r}"]
    return []


def csv_diffs(text_a, text_b):
    rows_a = list(csv.reader(io.StringIO(text_a)))
    rows_b = list(csv.reader(io.StringIO(text_b)))
    if not rows_a or not rows_b:
        return [] if rows_a == rows_b else ["one file is empty"]
    head_a, head_b = rows_a[0], rows_b[0]
    if head_a != head_b:
        return [f"header {head_a} vs {head_b}"]
    keep = [i for i, h in enumerate(head_a) if not VOLATILE.search(h)]
    if len(rows_a) != len(rows_b):
        return [f"{len(rows_a) - 1} rows vs {len(rows_b) - 1}"]
    out = []
    for r, (x, y) in enumerate(zip(rows_a[1:], rows_b[1:]), start=1):
        for i in keep:
            xv = x[i] if i < len(x) else None
            yv = y[i] if i < len(y) else None
            if xv != yv:
                out.append(f"row {r} `{head_a[i]}`: {xv} vs {yv}")
    return out


WALL_SENTENCE = re.compile(r"\bin \d+(\.\d+)? s\b")


def masked_lines(text):
    """The lines, with the cells of Markdown-table columns whose header is volatile and the
    sentences "... in 12.3 s" masked."""
    lines = text.splitlines()
    separator = lambda l: l.startswith("|") and set(l) <= set("|-: ")
    out, volatile_columns = [], set()
    for i, line in enumerate(lines):
        if line.startswith("|") and not separator(line):
            cells = line.split("|")
            if i + 1 < len(lines) and separator(lines[i + 1]):
                volatile_columns = {j for j, c in enumerate(cells) if VOLATILE.search(c.strip())}
            else:
                cells = ["<volatile>" if j in volatile_columns else c for j, c in enumerate(cells)]
                line = "|".join(cells)
        elif not line.startswith("|"):
            volatile_columns = set()
        out.append(WALL_SENTENCE.sub("in <volatile> s", line))
    return out


def line_diffs(text_a, text_b):
    la, lb = masked_lines(text_a), masked_lines(text_b)
    out = []
    if len(la) != len(lb):
        out.append(f"{len(la)} lines vs {len(lb)}")
    for i, (x, y) in enumerate(zip(la, lb), start=1):
        if x != y:
            out.append(f"line {i}: {x[:100]!r} vs {y[:100]!r}")
    return out


def compare(path_a, path_b):
    raw_a, raw_b = path_a.read_bytes(), path_b.read_bytes()
    if raw_a == raw_b:
        return []
    suffix = path_a.suffix.lower()
    try:
        text_a, text_b = raw_a.decode(), raw_b.decode()
    except UnicodeDecodeError:
        return [f"binary files differ ({len(raw_a)} vs {len(raw_b)} bytes)"]
    if suffix == ".json":
        return json_diffs(json.loads(text_a), json.loads(text_b))
    if suffix == ".csv":
        return csv_diffs(text_a, text_b)
    return line_diffs(text_a, text_b)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("old", type=Path)
    parser.add_argument("new", type=Path)
    parser.add_argument("--only", nargs="*", default=[], help="experiments (sub-folders) to compare")
    parser.add_argument("--ignore", nargs="*", default=[], help="more globs of files to leave out")
    args = parser.parse_args()
    for d in (args.old, args.new):
        if not d.is_dir():
            sys.exit(f"{d}: not a folder")
    ignored = DEFAULT_IGNORED + args.ignore

    def files(root):
        out = set()
        for p in root.rglob("*"):
            rel = p.relative_to(root).as_posix()
            if not p.is_file() or any(fnmatch.fnmatch(rel, g) for g in ignored):
                continue
            if args.only and rel.split("/")[0] not in args.only:
                continue
            out.add(rel)
        return out

    old, new = files(args.old), files(args.new)
    differing = 0
    for rel in sorted(old - new):
        print(f"only in {args.old}: {rel}")
        differing += 1
    for rel in sorted(new - old):
        print(f"only in {args.new}: {rel}")
        differing += 1
    same = 0
    for rel in sorted(old & new):
        diffs = compare(args.old / rel, args.new / rel)
        if not diffs:
            same += 1
            continue
        differing += 1
        print(f"{rel}: {len(diffs)} difference(s)")
        for d in diffs[:SHOWN]:
            print(f"    {d}")
    print(f"{same} file(s) identical in every number, {differing} differ")
    sys.exit(1 if differing else 0)


if __name__ == "__main__":
    main()
