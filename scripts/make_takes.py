#!/usr/bin/env python3
"""Long takes from a folder of BVH clips of one skeleton layout, for the explorer's takes view
(scripts/screenshots.sh) and manual runs: the clips, shuffled with a fixed seed, dealt into
TAKES takes and written one after the other (the first clip's HIERARCHY, every clip's frames),
with a segments.csv labelling each clip's frames from the folder's labels.csv (its `content`
column) when there is one.

    scripts/make_takes.py SRC_DIR OUT_DIR [--takes N] [--seed S]
"""
import argparse
import csv
import os
import random
import sys


def frames_of(path):
    """The file's HIERARCHY lines, its Frame Time line and its frame lines."""
    with open(path) as f:
        lines = f.read().split("\n")
    motion = lines.index("MOTION")
    frames = [l for l in lines[motion + 3:] if l.strip()]
    return lines[:motion], lines[motion + 2], frames


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("src")
    ap.add_argument("out")
    ap.add_argument("--takes", type=int, default=12)
    ap.add_argument("--seed", type=int, default=7)
    args = ap.parse_args()
    labels = {}
    labels_csv = os.path.join(args.src, "labels.csv")
    if os.path.exists(labels_csv):
        with open(labels_csv) as f:
            labels = {r["file"]: r.get("content", "") for r in csv.DictReader(f)}
    files = sorted(f for f in os.listdir(args.src) if f.endswith(".bvh"))
    if not files:
        sys.exit(f"no .bvh files in {args.src}")
    random.Random(args.seed).shuffle(files)
    os.makedirs(args.out, exist_ok=True)
    rows = ["file,start_frame,end_frame,label"]
    total = 0
    for t in range(min(args.takes, len(files))):
        name = f"take_{t + 1:02d}.bvh"
        header, frame_time, frames, width = None, None, [], None
        for f in files[t :: args.takes]:
            h, ft, fr = frames_of(os.path.join(args.src, f))
            channels = len(fr[0].split())
            if header is None:
                header, frame_time, width = h, ft, channels
            if channels != width:
                sys.exit(f"{f}: {channels} channels a frame, the take's rig has {width}")
            label = labels.get(f) or f
            rows.append(f"{name},{len(frames)},{len(frames) + len(fr)},{label}")
            frames += fr
        total += len(frames)
        with open(os.path.join(args.out, name), "w") as out:
            out.write("\n".join(header + ["MOTION", f"Frames:\t{len(frames)}", frame_time] + frames) + "\n")
    with open(os.path.join(args.out, "segments.csv"), "w") as out:
        out.write("\n".join(rows) + "\n")
    print(f"{args.out}: {min(args.takes, len(files))} takes, {total} frames")


if __name__ == "__main__":
    main()
