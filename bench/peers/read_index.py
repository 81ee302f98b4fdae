#!/usr/bin/env python3
"""Opens a mocurve feature index (Arrow IPC) with pyarrow and prints what is in it.

    bench/peers/.venv/bin/pip install pyarrow   # once
    bench/peers/.venv/bin/python bench/peers/read_index.py INDEX [--motion N]

INDEX is `DIR/index.arrow` from `mocurve scale ... --save-index DIR`, or a library's index
file in the cache folder (`~/.cache/mocurve/NAME-HASH.idx`). Prints the format tag and the
header (library, parameters, curve names, the first-pass table's quantisation), every column
with its type and bytes, and one motion's curves and first-pass row, decoded as the engine
reads them: curves at the working length as f64 (curve after curve), segment means as u16
steps, value = origin + step * steps (means rounded down, upper envelopes up).
"""

import argparse
import json

import pyarrow as pa
import pyarrow.ipc as ipc


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("index")
    parser.add_argument("--motion", type=int, default=0)
    args = parser.parse_args()

    # A memory map: pyarrow reads only the batches and columns asked for.
    with pa.memory_map(args.index, "r") as source:
        reader = ipc.open_file(source)
        schema = reader.schema
        meta = {k.decode(): v.decode() for k, v in (schema.metadata or {}).items()}
        header = json.loads(meta["mocurve.header"])
        print(f"format   {meta['mocurve.format']}")
        print(f"library  {header['library'] or '(generated)'}")
        print(f"params   {header['params']}")
        print(f"curves   {', '.join(header['curve_names'])}")
        print(f"steps    origin {header['origin']}, step {header['step']}")
        print(f"batches  {reader.num_record_batches}, failed files {len(header['failed'])}")

        table = reader.read_all()
        print(f"motions  {table.num_rows}")
        print(f"{'column':<16} {'type':<40} {'bytes':>14} {'per motion':>11}")
        for name, column in zip(table.column_names, table.columns):
            nbytes = column.nbytes
            per = nbytes / max(table.num_rows, 1)
            print(f"{name:<16} {str(column.type):<40} {nbytes:>14,} {per:>11.0f}")

        n = args.motion
        if not 0 <= n < table.num_rows:
            raise SystemExit(f"--motion {n}: the index has {table.num_rows} motions")
        row = {name: table.column(name)[n].as_py() for name in ("path", "frames", "label")}
        print(f"\nmotion {n}: {row}")
        m = header["params"]["length"]
        values = table.column("values")[n].values.to_pylist()
        for k, name in enumerate(header["curve_names"]):
            curve = values[k * m:(k + 1) * m]
            print(f"  {name:<12} first {curve[0]:8.3f}  last {curve[-1]:8.3f}  "
                  f"mean {sum(curve) / len(curve):8.3f}")
        origin, step = header["origin"], header["step"]
        summary = table.column("summary_mean")[n].values.to_pylist()
        per_curve = len(summary) // max(len(header["curve_names"]), 1)
        means = [origin + step * s for s in summary[:per_curve]]
        print(f"  summary segment means of {header['curve_names'][0]}: "
              f"{', '.join(f'{x:.2f}' for x in means)}")


if __name__ == "__main__":
    main()
