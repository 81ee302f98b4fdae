#!/bin/bash
# mocurve beside the UCR-style numba peer (../shared/peers/ucr_numba.py) on the same curves:
# exports SPEC §9's clip or §9 set, then for each length and cost runs, block by block (so the
# tools alternate and see the same machine load): mocurve cascade on 1 thread, the peer on 1
# thread, mocurve brute force on 1 thread, mocurve cascade on 2 threads; ROUNDS times (default
# 3) in turn. Prints one row per block: each tool's median ms per query (the median over the
# rounds of each round's median), the peer's ratio to the 1-thread cascade (the median of the
# rounds' ratios, each from one round), and how many queries' answers agree in every round
# (the cascade's nearest motion and distance bit for bit with brute force's on both thread
# counts, the peer's distance within 1e-9 relative). Rounds, because a block of 50 queries
# that takes 25 ms can fall in a burst of another tenant's load that a 250 ms block averages.
# Usage: [ROUNDS=R] bench/peers/ucr.sh MOCURVE DATA PEER [SET [QUERIES [LENGTHS...]]]
#   e.g. bench/peers/ucr.sh target/release/mocurve ../shared/mocap/bandai1 \
#        ../shared/peers/ucr_numba.py clip 50 128 256 512 1024
set -euo pipefail
B=$1; DATA=$2; PEER=$3; SET=${4:-clip}; Q=${5:-50}; shift $(( $# < 5 ? $# : 5 ))
LENGTHS=${*:-128 256 512 1024}
ROUNDS=${ROUNDS:-3}
TMP=$(mktemp -d); trap 'rm -rf "$TMP"' EXIT
median() { python3 -c "import json,sys; print(f\"{1000*json.load(open(sys.argv[1]))['seconds_per_query_median']:.2f}\")" "$1"; }
agree() { python3 - "$@" <<'PY'
import json, sys
c1, c2, n1, peer = (json.load(open(f))['answers'] for f in sys.argv[1:5])
same = lambda a, b: a['nearest'] == b['nearest'] and a['distance'] == b['distance']
close = lambda a, b: abs(a['distance'] - b['distance']) <= 1e-9 * max(1.0, abs(b['distance']))
ok = sum(1 for a, b, c, p in zip(c1, c2, n1, peer) if same(a, c) and same(b, c) and close(p, c))
print(f"{ok} / {len(n1)}")
PY
}
echo "| set | length | cost | cascade 1 thread | peer 1 thread | peer / cascade | brute force 1 thread | cascade 2 threads | answers agree |"
echo "|---|---:|---|---:|---:|---:|---:|---:|---:|"
for L in $LENGTHS; do
  F=$TMP/$SET$L.npy
  "$B" export-curves "$DATA" --set "$SET" --length "$L" --out "$F" > /dev/null
  for cost in paper abs; do
    rm -f "$TMP"/r*.txt
    for round in $(seq "$ROUNDS"); do
      "$B" knn "$F" --bound cascade --cost $cost --queries "$Q" --threads 1 > "$TMP/c1.json"
      NUMBA_NUM_THREADS=1 python3 "$PEER" "$F" --queries "$Q" --cost $cost > "$TMP/peer.json"
      "$B" knn "$F" --bound none --cost $cost --queries "$Q" --threads 1 > "$TMP/n1.json"
      "$B" knn "$F" --bound cascade --cost $cost --queries "$Q" --threads 2 > "$TMP/c2.json"
      c1=$(median "$TMP/c1.json"); p=$(median "$TMP/peer.json")
      echo "$c1" >> "$TMP/rc1.txt"; echo "$p" >> "$TMP/rpeer.txt"
      median "$TMP/n1.json" >> "$TMP/rn1.txt"; median "$TMP/c2.json" >> "$TMP/rc2.txt"
      python3 -c "print($p/$c1)" >> "$TMP/rratio.txt"
      agree "$TMP/c1.json" "$TMP/c2.json" "$TMP/n1.json" "$TMP/peer.json" >> "$TMP/ragree.txt"
    done
    mid() { python3 -c "import statistics,sys; print(f'{statistics.median(float(l) for l in open(sys.argv[1])):.2f}')" "$1"; }
    ratio=$(python3 -c "import statistics,sys; print(f'{statistics.median(float(l) for l in open(sys.argv[1])):.1f}x')" "$TMP/rratio.txt")
    # The fewest agreeing answers of any round.
    answers=$(sort -n "$TMP/ragree.txt" | head -1)
    echo "| $SET | $L | $cost | $(mid "$TMP/rc1.txt") | $(mid "$TMP/rpeer.txt") | $ratio | $(mid "$TMP/rn1.txt") | $(mid "$TMP/rc2.txt") | $answers |"
  done
done
