#!/usr/bin/env python3
"""mocurve against dtaidistance on the same curves and the same exact 1-NN queries.

Exports the curves the scan sees (`mocurve export-curves`), runs leave-one-out exact 1-NN for
the first N motions with mocurve (`mocurve knn`, cascade of bounds, squared cost) and with
dtaidistance's C distance matrix (OpenMP, window = the same Sakoe-Chiba band), checks that both
find the same nearest motions at the same distances, and prints seconds per query for both with
their ratio. The motion distance is the sum over the curves of each curve's DTW with the squared
cost; dtaidistance returns the square root of that per curve, so its values are squared before
summing. Usage: bench/peers/run.py --mocurve target/release/mocurve --data DIR [--length 128]
"""

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
from dtaidistance import dtw


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mocurve", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--length", type=int, default=128)
    ap.add_argument("--queries", type=int, default=50)
    ap.add_argument("--epsilon", type=float, default=0.2)
    ap.add_argument("--threads", type=int, default=0)
    args = ap.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        npy = os.path.join(tmp, "curves.npy")
        subprocess.run([args.mocurve, "export-curves", args.data, "--length", str(args.length),
                        "--out", npy], check=True, stdout=subprocess.DEVNULL)
        def knn(bound):
            return json.loads(subprocess.run(
                [args.mocurve, "knn", npy, "--queries", str(args.queries), "--epsilon",
                 str(args.epsilon), "--cost", "squared", "--bound", bound,
                 "--threads", str(args.threads)],
                check=True, capture_output=True, text=True).stdout)
        ours = knn("cascade")
        brute = knn("none")
        data = np.load(npy)  # motions x curves x m
    n, k, m = data.shape
    band = ours["band"]
    # dtaidistance's window w allows |i - j| < w, so the band r is window r + 1 (checked below
    # by the distances agreeing).
    window = band + 1
    series = [[np.ascontiguousarray(data[i, c]) for i in range(n)] for c in range(k)]
    peer = []
    for q in range(min(args.queries, n)):
        t = time.perf_counter()
        total = np.zeros(n)
        for c in range(k):
            row = dtw.distance_matrix_fast(series[c], block=((q, q + 1), (0, n), False),
                                           compact=True, window=window, parallel=True)
            total += np.asarray(row) ** 2
        total[q] = math.inf
        best = int(np.argmin(total))
        peer.append((q, best, float(total[best]), time.perf_counter() - t))

    same = 0
    for a, (q, best, dist, _) in zip(ours["answers"], peer):
        ok = a["nearest"] == best or abs(a["distance"] - dist) <= 1e-6 * max(dist, 1.0)
        close = abs(a["distance"] - dist) <= 1e-6 * max(dist, 1.0)
        if ok and close:
            same += 1
        else:
            print(f"query {q}: mocurve {a['nearest']} at {a['distance']:.6f}, "
                  f"dtaidistance {best} at {dist:.6f}", file=sys.stderr)
    same += 0 if all(a["nearest"] == b["nearest"] or abs(a["distance"] - b["distance"])
                     <= 1e-6 * max(b["distance"], 1.0)
                     for a, b in zip(brute["answers"], ours["answers"])) else -len(peer)
    ours_s = ours["seconds_per_query_median"]
    brute_s = brute["seconds_per_query_median"]
    peer_s = statistics.median(p[3] for p in peer)
    print(f"curves: {n} motions x {k} curves x {m} samples, band r = {band}, squared cost, "
          f"{len(peer)} queries, {os.cpu_count()} cores")
    print(f"answers equal (mocurve cascade, mocurve brute force, dtaidistance): {same} of {len(peer)}")
    print(f"mocurve cascade (exact):              {ours_s * 1e3:9.3f} ms per query (median)")
    print(f"mocurve brute force (8-lane cDTW):    {brute_s * 1e3:9.3f} ms per query (median)")
    print(f"dtaidistance (C, OpenMP, matrix row): {peer_s * 1e3:9.3f} ms per query (median)")
    print(f"ratio dtaidistance / mocurve cascade: {peer_s / ours_s:9.1f}x")
    print(f"ratio dtaidistance / mocurve brute:   {peer_s / brute_s:9.1f}x")
    return 0 if same == len(peer) else 1


if __name__ == "__main__":
    sys.exit(main())
