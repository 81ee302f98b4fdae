#!/usr/bin/env python3
"""mocurve find against dtaidistance's subsequence search, one curve, the same takes and queries.

For each query (a clip and a frame range) `mocurve find --curves NAME` searches every window of
every take of DIR on that one curve (squared cost, no exclusion zone, so the k best windows
may overlap, as dtaidistance reports them) and writes the curves it searched (`--write-curves`:
the query and every take at the working frame rate). dtaidistance's SubsequenceSearch (its
LB_Keogh and early-abandoning DTW in C, window = band + 1, which is the same Sakoe-Chiba band)
then searches the same windows of the same numbers. The script checks that both find the same
windows at the same distances (dtaidistance returns the square root of the squared-cost sum)
and prints each tool's time and the ratio, median over the queries, alternating the tools.

Usage: bench/peers/subseq.py --mocurve target/release/mocurve --takes DIR --query FILE:A..B ...
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
from dtaidistance.subsequence.subsequencesearch import SubsequenceSearch


def run_mocurve(args, query, frames, out):
    cmd = [args.mocurve, "find", "--library", args.takes, "--query", query,
           "--query-frames", frames, "--curves", args.curve, "--cost", "squared",
           "--exclusion", "1", "-k", str(args.k), "--threads", "1", "--no-cache", "--json",
           "--write-curves", out]
    report = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    return report


def run_dtai(curves, k):
    query = np.asarray(curves["query"][0], dtype=np.double)
    n = len(query)
    windows, places = [], []
    for t, take in enumerate(curves["takes"]):
        values = np.asarray(take["curves"][0], dtype=np.double)
        if len(values) < n:
            continue
        view = np.lib.stride_tricks.sliding_window_view(values, n)
        windows.append(view)
        places.extend((t, s) for s in range(view.shape[0]))
    series = np.ascontiguousarray(np.concatenate(windows))
    started = time.perf_counter()
    search = SubsequenceSearch(query, series, dists_options={"window": curves["band"] + 1},
                               use_lb=True)
    best = search.kbest_matches_fast(k=k)
    elapsed = time.perf_counter() - started
    found = [(m.distance, places[m.idx]) for m in best]
    return found, elapsed, len(places)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mocurve", required=True)
    ap.add_argument("--takes", required=True)
    ap.add_argument("--query", action="append", required=True, help="FILE:A..B")
    ap.add_argument("--curve", default="r_upper_arm")
    ap.add_argument("-k", type=int, default=5)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for q in args.query:
            file, frames = q.rsplit(":", 1)
            out = os.path.join(tmp, "curves.json")
            times_m, times_d = [], []
            for _ in range(args.repeat):
                report = run_mocurve(args, file, frames, out)
                times_m.append(report["stats"]["elapsed_ms"] / 1e3)
                with open(out) as f:
                    curves = json.load(f)
                found, elapsed, windows = run_dtai(curves, args.k)
                times_d.append(elapsed)
            files = [t["file"] for t in curves["takes"]]
            ours = [(m["distance"], (files.index(m["file"]), m["start_frame"]))
                    for m in report["matches"]]
            # mocurve reports frames in the take's own numbering; at 30 fps (bandai1) they are
            # the working frames dtaidistance's places are in.
            agree = len(ours) == len(found) and all(
                abs(a[0] - b[0] ** 2) <= 1e-6 * max(a[0], 1.0) and a[1] == b[1]
                for a, b in zip(ours, found))
            tm, td = statistics.median(times_m), statistics.median(times_d)
            rows.append((q, windows, len(curves["query"][0]), curves["band"], agree, tm, td))
            if not agree:
                print(f"{q}: answers differ:\n  mocurve {ours}\n  dtaidistance "
                      f"{[(d * d, p) for d, p in found]}", file=sys.stderr)
    print("| query | windows (frames, band) | same answers | mocurve find, 1 thread | "
          "dtaidistance | ratio |")
    print("|---|---:|:---:|---:|---:|---:|")
    for q, windows, n, band, agree, tm, td in rows:
        print(f"| {os.path.basename(q)} | {windows:,} ({n}, {band}) | {'yes' if agree else 'NO'} "
              f"| {tm * 1e3:.1f} ms | {td * 1e3:.1f} ms | {td / tm:.1f}x |")
    return 0 if all(r[4] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
