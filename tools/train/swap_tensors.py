#!/usr/bin/env python3
"""Copy a safetensors file, taking the tensors under a name prefix from another file.

    python3 tools/train/swap_tensors.py BASE DONOR PREFIX OUT

Every tensor of BASE is written to OUT unchanged, except those whose name starts
with PREFIX, which are taken from DONOR (same names, shapes and dtypes, or it
is an error that names the tensor). Standard library only.

Used to rebuild a stage-2 initialisation after the fact: the trained model's
`global.*`, `grasp.*` and `critic.*` with the `local.*` tensors of the
stage-1 output (still at their seeded init, which stages 1 and 2 never touch),
so that `train --init OUT_DIR --from-stage 3 --no-residual` retrains stage 3
from the same start as the model it is an ablation of (weights/README.md).
"""
import json
import struct
import sys


def read(path):
    with open(path, "rb") as f:
        raw = f.read()
    (n,) = struct.unpack("<Q", raw[:8])
    return raw, json.loads(raw[8 : 8 + n]), 8 + n


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    base, donor, prefix, out = sys.argv[1:]
    braw, bhead, boff = read(base)
    draw, dhead, doff = read(donor)
    data = bytearray(braw)
    swapped = 0
    for name, t in bhead.items():
        if name == "__metadata__" or not name.startswith(prefix):
            continue
        d = dhead.get(name)
        if d is None:
            sys.exit(f"{donor}: no tensor {name}")
        if d["shape"] != t["shape"] or d["dtype"] != t["dtype"]:
            sys.exit(f"{name}: {donor} has {d['dtype']} {d['shape']}, {base} has {t['dtype']} {t['shape']}")
        s, e = t["data_offsets"]
        ds, de = d["data_offsets"]
        data[boff + s : boff + e] = draw[doff + ds : doff + de]
        swapped += 1
    if swapped == 0:
        sys.exit(f"{base}: no tensor starts with {prefix!r}")
    with open(out, "wb") as f:
        f.write(data)
    print(f"{out}: {swapped} tensors under {prefix!r} from {donor}, the rest from {base}")


if __name__ == "__main__":
    main()
