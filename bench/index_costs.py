#!/usr/bin/env python3
"""What a query through the feature index costs, from the command line (docs/results.md §8).

    bench/index_costs.py --mocurve target/release/mocurve --index DIR/index.arrow [--cold]
    bench/index_costs.py --mocurve target/release/mocurve --library ../shared/mocap

Each query is a fresh process, timed by /usr/bin/time -v (wall time, peak resident memory),
with the JSON stats' open_ms and scan_ms. With --index: motions of the saved index as queries
(`--query-motion`), the cascade and brute force alternated query by query; with --cold the
index file's pages are dropped from the page cache before each query (posix_fadvise
DONTNEED on that file only). With --library: --queries motion files spread evenly over the
library's sorted .bvh files, through a cache folder of this script's own (built once, before
the timed runs). --repeat R runs each query R times per bound (alternating). Prints one line per
run, the medians over every run, per query the median of its R runs for each bound and on how
many queries the cascade's is below brute force's; the machine's load average at the start and
end.
"""

import argparse
import json
import os
import statistics
import subprocess
import tempfile


def drop_from_cache(path):
    fd = os.open(path, os.O_RDONLY)
    try:
        os.posix_fadvise(fd, 0, 0, os.POSIX_FADV_DONTNEED)
    finally:
        os.close(fd)


def run(cmd):
    out = subprocess.run(["/usr/bin/time", "-v"] + cmd, capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(out.stderr)
    wall = rss = None
    for line in out.stderr.splitlines():
        line = line.strip()
        if line.startswith("Elapsed (wall clock)"):
            t = line.rsplit(" ", 1)[1].split(":")
            wall = float(t[-1]) + 60 * float(t[-2])
        if line.startswith("Maximum resident set size"):
            rss = int(line.rsplit(" ", 1)[1]) / 1024
    return json.loads(out.stdout), wall, rss


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mocurve", required=True)
    p.add_argument("--index")
    p.add_argument("--library")
    p.add_argument("--cold", action="store_true")
    p.add_argument("--queries", type=int, default=5)
    p.add_argument("--repeat", type=int, default=1)
    args = p.parse_args()
    print("load average at start:", open("/proc/loadavg").read().split()[:3])
    rows = []
    if args.index:
        size = os.path.getsize(args.index)
        print(f"index {args.index}: {size / 2**20:.1f} MiB")
        n = None
        for q in [q for q in range(args.queries) for _ in range(args.repeat)]:
            for bound in ["cascade", "none"]:
                motion = (q * 7919 + 13) % (n or 1_000_000_000)
                if args.cold:
                    drop_from_cache(args.index)
                report, wall, rss = run([args.mocurve, "query", "--index", args.index,
                                         "--query-motion", str(motion), "-k", "1",
                                         "--bound", bound, "--json"])
                n = report["stats"]["index"]["reused"]
                rows.append((bound, motion, report, wall, rss))
    else:
        cache = tempfile.mkdtemp(prefix="mocurve-costs-")
        files = sorted(os.path.join(root, f) for root, _, fs in os.walk(args.library)
                       for f in fs if f.endswith(".bvh"))
        count = min(args.queries, len(files))
        queries = [files[i * len(files) // count] for i in range(count)]
        base = [args.mocurve, "query", "--library", args.library, "--cache-dir", cache,
                "-k", "1", "--json"]
        run(base + ["--query", queries[0]])  # builds the cache folder's index
        for q in [q for q in queries for _ in range(args.repeat)]:
            for bound in ["cascade", "none"]:
                report, wall, rss = run(base + ["--query", q, "--bound", bound])
                rows.append((bound, os.path.basename(q), report, wall, rss))
    for bound, q, r, wall, rss in rows:
        s = r["stats"]
        m = r["matches"][0]
        read = (s.get("index") or {}).get("motions_read")
        print(f"{bound:<8} {str(q):<40} open {s['open_ms']:7.1f} ms  scan {s['scan_ms']:7.2f} ms"
              f"  wall {wall:5.2f} s  peak {rss:7.1f} MiB  first-pass builds "
              f"{s['first_pass_builds']}  motions read {read}"
              f"  -> {os.path.basename(m['file'])} {m['distance']:.2f}")
    for bound in ["cascade", "none"]:
        sel = [row for row in rows if row[0] == bound]
        med = lambda f: statistics.median(f(row) for row in sel)
        print(f"median {bound:<8} open {med(lambda r: r[2]['stats']['open_ms']):7.1f} ms"
              f"  scan {med(lambda r: r[2]['stats']['scan_ms']):7.2f} ms"
              f"  wall {med(lambda r: r[3]):5.2f} s  peak {med(lambda r: r[4]):7.1f} MiB")
    # Per query, the median of its runs for each bound.
    per = {}
    for bound, q, r, _, _ in rows:
        per.setdefault(q, {}).setdefault(bound, []).append(r["stats"]["scan_ms"])
    below = 0
    for q, v in per.items():
        c, b = statistics.median(v["cascade"]), statistics.median(v["none"])
        below += c < b
        if args.repeat > 1:
            print(f"query {str(q):<40} scan_ms median of {args.repeat}: cascade {c:7.2f}"
                  f"  brute force {b:7.2f}")
    print(f"cascade's scan_ms below brute force's on {below} of {len(per)} queries"
          + (f" (medians of {args.repeat} runs each)" if args.repeat > 1 else ""))
    # Same answers from both bounds, query by query.
    by_query = {}
    for bound, q, r, _, _ in rows:
        by_query.setdefault(q, {})[bound] = [(m["file"], m["distance"]) for m in r["matches"]]
    agree = sum(1 for v in by_query.values() if v.get("cascade") == v.get("none"))
    print(f"cascade and brute force agree on {agree} of {len(by_query)} queries")
    print("load average at end:", open("/proc/loadavg").read().split()[:3])


if __name__ == "__main__":
    main()
