#!/usr/bin/env python3
"""Compares the kernel times (bench/kernel_times.cpp's CSV) of runs on 1 and on N threads.

Usage: kernel_times.py N ONE_THREAD.csv [...] -- N_THREADS.csv [...]
Each side's figure for a row is the median over its files (rounds). Prints a Markdown table, rows by
their one-thread seconds: the speed-up of each kernel, and the seconds it keeps beyond a perfect
division among N threads ("lost": t_N - t_1/N), whose sum over the rows is what stops the whole run
from speeding up N times.
"""
import csv
import statistics
import sys


def read_rows(paths):
    """{(kind, name): (calls, [seconds per file])} over the files of one side."""
    rows = {}
    for path in paths:
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                key = (row["kind"], row["name"])
                calls, seconds = rows.get(key, (int(row["calls"]), []))
                seconds.append(float(row["seconds"]))
                rows[key] = (calls, seconds)
    return rows


def main(argv):
    if len(argv) < 4 or "--" not in argv:
        sys.exit(__doc__)
    threads = int(argv[0])
    split = argv.index("--")
    one, many = read_rows(argv[1:split]), read_rows(argv[split + 1:])
    total_one = statistics.median(one[("total", "initialise to finalise")][1])
    total_many = statistics.median(many[("total", "initialise to finalise")][1])
    print(f"| kind | name | calls | 1 thread (s) | {threads} threads (s) | speed-up | lost (s) | share of the loss |")
    print("|---|---|---|---|---|---|---|---|")
    loss = total_many - total_one / threads
    keys = sorted((k for k in one if k in many and k[0] != "total"), key=lambda k: -statistics.median(one[k][1]))
    for key in keys:
        t1, tn = statistics.median(one[key][1]), statistics.median(many[key][1])
        lost = tn - t1 / threads
        if t1 < 1e-3 * total_one and lost < 1e-3 * loss:
            continue  # below a thousandth of the run on both counts
        speed_up = f"{t1 / tn:.2f}" if tn > 0 else "-"
        print(f"| {key[0]} | {key[1]} | {one[key][0]} | {t1:.3f} | {tn:.3f} | {speed_up} | {lost:.3f} | {lost / loss:.0%} |")
    print(f"| total | | | {total_one:.3f} | {total_many:.3f} | {total_one / total_many:.2f} | {loss:.3f} | 100% |")


if __name__ == "__main__":
    main(sys.argv[1:])
