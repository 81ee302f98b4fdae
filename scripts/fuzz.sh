#!/usr/bin/env bash
# Runs one fuzz target for a number of minutes with cargo-fuzz (libFuzzer), on the stable
# toolchain (RUSTC_BOOTSTRAP=1 lets cargo-fuzz pass its nightly flags):
#   scripts/fuzz.sh bvh|asf|amc|mapping|fbx|gltf [MINUTES=15]
# The corpus grows in fuzz/corpus/TARGET (seeded from tests/data, assets/demo and, when present,
# ../shared/mocap/odd); crashes land in fuzz/artifacts/TARGET. Turn each into a file under
# tests/data/bad/ with its expected error in tests/bad_input.rs.
set -euo pipefail
target="${1:?usage: scripts/fuzz.sh bvh|asf|amc|mapping|fbx|gltf [MINUTES]}"
minutes="${2:-15}"
cd "$(dirname "$0")/.."
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
export RUSTC_BOOTSTRAP=1
corpus="fuzz/corpus/$target"
mkdir -p "$corpus"
case "$target" in
  bvh)
    cp -n tests/data/good/*.bvh tests/data/bad/*.bvh "$corpus"/ 2>/dev/null || true
    cp -n assets/demo/walk_normal_001.bvh assets/demo/kick_big_001.bvh "$corpus"/ || true
    data="${MOCURVE_DATA:-../shared/mocap}/odd"
    if [ -d "$data" ]; then
      for f in "$data"/*.bvh; do head -c 60000 "$f" > "$corpus/odd_$(basename "$f")"; done
    fi
    ;;
  asf) cp -n tests/data/bad/*.asf "$corpus"/ || true ;;
  amc) cp -n tests/data/bad/*.amc "$corpus"/ || true ;;
  mapping) head -c 64 /dev/urandom > "$corpus/seed" ;;
  fbx | gltf)
    # The smallest real files of each format as seeds (binary FBX, GLB), and a .gltf the
    # tests write with an embedded buffer; inputs up to 1 MiB.
    max_len=1048576
    ext="$target"; [ "$target" = gltf ] && ext=glb
    data="${MOCURVE_DATA:-../shared/mocap}/$target"
    if [ -d "$data" ]; then
      ls -S "$data"/*."$ext" | tail -3 | while read -r f; do cp -n "$f" "$corpus"/; done
    fi
    cp -n tests/data/exporters/*."$ext" "$corpus"/ 2>/dev/null || true
    ;;
esac
cargo fuzz run --release --debug-assertions "$target" "$corpus" -- \
  -max_total_time=$((minutes * 60)) -rss_limit_mb=2048 -timeout=10 -max_len=${max_len:-65536} \
  -print_final_stats=1
