#!/usr/bin/env python3
"""Checks that every column of a recorded baseline trace.csv has the same
value text in a new trace.csv (new columns may be added; `-0` in the
baseline may be written `0`).

    scripts/trace-columns-unchanged.py BASELINE_DIR NEW_DIR

Both folders hold one sub-folder per scenario with a trace.csv (as
`scripts/traces-unchanged.sh record` writes them). Exit 1 on any difference.
"""
import csv
import sys
from pathlib import Path


def columns(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: [r[i] for r in body] for i, name in enumerate(header)}


def main(base_dir, new_dir):
    status = 0
    for base in sorted(Path(base_dir).glob("*/trace.csv")):
        name = base.parent.name
        new = Path(new_dir) / name / "trace.csv"
        old_cols, new_cols = columns(base), columns(new)
        bad = []
        for col, values in old_cols.items():
            got = new_cols.get(col)
            want = ["0" if v == "-0" else v for v in values]
            if got != want:
                bad.append(col)
        added = [c for c in new_cols if c not in old_cols]
        if bad:
            status = 1
            print(f"DIFFERS: {name}: {', '.join(bad)}")
        else:
            print(f"same:    {name}: {len(old_cols)} columns identical; added {len(added)}: {' '.join(added)}")
    return status


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
