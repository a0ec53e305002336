#!/usr/bin/env python3
"""What unmeasured gaps do to the PSD: line_record.py records (55 m spans, 0.25 m, 3 km) with and without three
gaps (150 m of empty heights, 60 m of rows cut, 6 m empty), the upper envelope's Yule-Walker PSD summed over four
bands, gapped over whole, for ten seeds.

    python3 tests/sweep/gap_psd.py [SEEDS]      # $CWI as in sweep.py; prints each band's geometric mean and log sd

Standard library only; CI never runs this script (docs/validation.md, "Gaps").
"""
import json
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import line_record  # noqa: E402
from sweep import binary  # noqa: E402

BANDS = [(0.0034, 0.04), (0.04, 0.08), (0.08, 0.5), (0.5, 2.0)]
GAPS = [[800, 950, "blank"], [1800, 1860, "cut"], [2400, 2406, "blank"]]


def band_power(path):
    p = subprocess.run([binary(), "psd", path, "--method", "yule-walker", "--json"], capture_output=True, text=True,
                       check=True)
    s = json.loads(p.stdout)["spectrum"]
    return [sum(v for f, v in zip(s["f"], s["psd"]) if lo <= f < hi) for lo, hi in BANDS]


def main():
    seeds = range(10, 10 + (int(sys.argv[1]) if len(sys.argv) > 1 else 10))
    logs = []
    with tempfile.TemporaryDirectory() as folder:
        for seed in seeds:
            whole, gapped = os.path.join(folder, "whole.csv"), os.path.join(folder, "gapped.csv")
            line_record.make(dict(seed=seed, span=55, n=55, dx=0.25, out=whole))
            line_record.make(dict(seed=seed, span=55, n=55, dx=0.25, gaps=GAPS, out=gapped))
            logs.append([math.log(g / w) for g, w in zip(band_power(gapped), band_power(whole))])
    for k, (lo, hi) in enumerate(BANDS):
        values = [row[k] for row in logs]
        mean = sum(values) / len(values)
        sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (len(values) - 1))
        print(f"{lo}-{hi} 1/m: gapped / whole {math.exp(mean):.3f} (log sd {sd:.3f})")


if __name__ == "__main__":
    main()
