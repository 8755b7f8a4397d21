#!/usr/bin/env python3
"""Aggregates the summary.md tables of several demo runs (tools/demo-load.sh).

For each scenario: how many runs passed, and every figure of the table as
"median [min, max]" over the runs (a figure that is the same in every run,
such as a criterion's bound, is printed once). Prints a Markdown table.

Usage: tools/demo/aggregate.py RUN/summary.md...
"""
import re
import statistics
import sys

NUM = re.compile(r"-?\d+(?:\.\d+)?")


def read(path):
    rows = []
    with open(path) as f:
        lines = [l.strip() for l in f if l.startswith("|")]
    head = [c.strip() for c in lines[0].strip("|").split("|")]
    for l in lines[2:]:
        rows.append(dict(zip(head, [c.strip() for c in l.strip("|").split("|")])))
    return head, rows


def fmt(values, template_number):
    decimals = len(template_number.split(".")[1]) if "." in template_number else 0
    f = "%%.%df" % decimals
    lo, hi, med = min(values), max(values), statistics.median(values)
    if lo == hi:
        return f % lo
    return "%s [%s, %s]" % (f % med, f % lo, f % hi)


def merge(cells):
    """One cell from the same cell of every run: numbers aggregated in place."""
    template = cells[0]
    nums = [NUM.findall(c) for c in cells]
    if any(len(n) != len(nums[0]) for n in nums):
        return template + " (varies)"
    parts = NUM.split(template)
    out = parts[0]
    for k in range(len(nums[0])):
        out += fmt([float(n[k]) for n in nums], nums[0][k]) + parts[k + 1]
    return out


def main():
    paths = sys.argv[1:]
    if not paths:
        sys.exit(__doc__)
    runs = []
    head = None
    for p in paths:
        try:
            head, rows = read(p)
        except (OSError, IndexError):
            print("aggregate: %s: no table (the run did not finish)" % p)
            continue
        runs.append(rows)
    if not runs:
        return 1
    names = [r["scenario"] for r in runs[0]]
    out_head = ["scenario", "passed"] + [h for h in head if h not in ("scenario", "result")]
    print("| " + " | ".join(out_head) + " |")
    print("|" + "---|" * len(out_head))
    for name in names:
        rows = [r for run in runs for r in run if r["scenario"] == name]
        passed = sum(1 for r in rows if r["result"] == "PASS")
        cells = [name, "%d / %d" % (passed, len(paths))]
        for h in out_head[2:]:
            cells.append(merge([r.get(h, "?") for r in rows]))
        print("| " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
