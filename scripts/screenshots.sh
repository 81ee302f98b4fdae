#!/usr/bin/env bash
# Renders the explorer's screenshots into screenshots/ (1600x1000 PNGs) under a private Xvfb
# display, each with `mocurve --screenshot`: the window opens, runs what it is asked, waits until
# every background job is idle, saves the PNG and exits.
#
# The clips come from bandai1 in MOCURVE_DATA (default ../shared/mocap beside the clone); without
# it, from the embedded demo library. Xvfb is installed with apt-get when missing.
#
#   scripts/screenshots.sh            # all images
#   scripts/screenshots.sh takes      # only screenshots/takes.png
set -euo pipefail
cd "$(dirname "$0")/.."

export MOCURVE_DATA="${MOCURVE_DATA:-$(pwd)/../shared/mocap}"
OUT=screenshots
SIZE=1600x1000

if ! command -v Xvfb >/dev/null 2>&1; then
  SUDO=""
  if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends xvfb
fi
# The window renders through wgpu on Mesa's lavapipe (as the UI tests do).
if ! dpkg -s mesa-vulkan-drivers >/dev/null 2>&1; then
  SUDO=""
  if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends mesa-vulkan-drivers
fi
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  export XDG_RUNTIME_DIR="$(mktemp -d)"
fi

cargo build --release --quiet
BIN="${CARGO_TARGET_DIR:-target}/release/mocurve"

# A display number nobody uses.
DISPLAY_NUMBER=90
while [ -e "/tmp/.X${DISPLAY_NUMBER}-lock" ] || [ -e "/tmp/.X11-unix/X${DISPLAY_NUMBER}" ]; do
  DISPLAY_NUMBER=$((DISPLAY_NUMBER + 1))
done
Xvfb ":${DISPLAY_NUMBER}" -screen 0 1600x1000x24 -nolisten tcp >/dev/null 2>&1 &
XVFB_PID=$!
trap 'kill "$XVFB_PID" 2>/dev/null || true' EXIT
for _ in $(seq 1 50); do
  [ -e "/tmp/.X11-unix/X${DISPLAY_NUMBER}" ] && break
  sleep 0.1
done
export DISPLAY=":${DISPLAY_NUMBER}"
# Wayland would take precedence over the X display.
unset WAYLAND_DISPLAY WAYLAND_SOCKET

if [ -d "$MOCURVE_DATA/bandai1" ]; then
  BANDAI="$(cd "$MOCURVE_DATA/bandai1" && pwd)"
  OPEN=(--open "$BANDAI")
  WALK=dataset-1_walk_normal_001.bvh
  WAVE=dataset-1_byebye_normal_001.bvh
  PUNCH=dataset-1_punch_normal_001.bvh
else
  echo "no $MOCURVE_DATA/bandai1: using the embedded demo library"
  OPEN=()
  WALK=walk_normal_001.bvh
  WAVE=wave_normal_001.bvh
  PUNCH=kick_normal_001.bvh
fi

ONLY="${1:-}"
mkdir -p "$OUT"
shot() {
  local name="$1"
  shift
  if [ -n "$ONLY" ] && [ "$ONLY" != "$name" ]; then return; fi
  echo "screenshots/$name.png"
  "$BIN" "$@" --no-cache --window-size "$SIZE" --screenshot "$OUT/$name.png"
  # A palette of 256 colours halves the file and looks the same (ImageMagick, when there).
  if command -v convert >/dev/null 2>&1; then
    convert "$OUT/$name.png" -dither None -colors 256 "PNG8:$OUT/$name.png"
  fi
}

# The library with the first clip's skeleton and its curves.
shot library "${OPEN[@]}" --view motion
# The demo's walk: its curves, one curve's envelope band, its simplified curve and the
# envelope's simplified U'/L'.
shot envelopes --query walk_normal_001.bvh --view motion --epsilon 0.1
# A walk against its nearest match: the shaded LB_Keogh_Lowe area and the warping path.
shot comparison "${OPEN[@]}" --query "$WALK"
# The ranked matches of part of a wave goodbye.
shot matches "${OPEN[@]}" --query "$WAVE" --query-frames 10..90 --view motion
# Parameters tuned: a wide envelope (epsilon 0.5) on a punch, compared with its first match.
shot parameters "${OPEN[@]}" --query "$PUNCH" --epsilon 0.5
# The takes view: bandai1 dealt into 12 long takes (17.7 minutes, scripts/make_takes.py), a
# guide gesture of take 1 found in all of them, its five nearest places.
if [ -d "$MOCURVE_DATA/bandai1" ] && command -v python3 >/dev/null 2>&1; then
  TAKES="$(mktemp -d)"
  python3 scripts/make_takes.py "$BANDAI" "$TAKES" --takes 12 >/dev/null
  shot takes --open "$TAKES" --query take_01.bvh --query-frames 899..1019 --view takes --find-k 5
  rm -rf "$TAKES"
fi
ls -l "$OUT"
