#!/usr/bin/env python3
"""Side-by-side import benchmark: pandas.read_csv against `cwi bench import` on the same 1 000 000-row file.

    cargo build --release && python3 tests/bench/import_vs_pandas.py

Writes the file with `cwi bench import --write-file`, then alternates the two tools `ROUNDS` times so both
see the same machine state. Not run by CI (it needs pandas); the figures go to docs/perf.md.
"""
import os
import re
import statistics
import subprocess
import tempfile
import time

import pandas as pd

ROUNDS = 5
CWI = os.path.join(os.path.dirname(__file__), "..", "..", "target", "release", "cwi")


def main():
    path = os.path.join(tempfile.gettempdir(), "cwi-import-1m.csv")
    subprocess.run([CWI, "bench", "import", "--repeat", "1", "--write-file", path], check=True, capture_output=True)
    ours, theirs = [], []
    for _ in range(ROUNDS):
        out = subprocess.run([CWI, "bench", "import", path, "--repeat", "5"], check=True, capture_output=True, text=True).stdout
        ours.append(float(re.search(r"median ([0-9.]+) ms", out).group(1)))
        runs = []
        for _ in range(5):
            t = time.perf_counter()
            df = pd.read_csv(path)
            runs.append(1e3 * (time.perf_counter() - t))
        theirs.append(statistics.median(runs))
        assert len(df) == 1_000_000
    o, p = statistics.median(ours), statistics.median(theirs)
    print(f"cwi import (detect, parse, validate, grid): median {o:.1f} ms; pandas read_csv: median {p:.1f} ms; "
          f"ratio pandas/cwi {p / o:.2f}")


if __name__ == "__main__":
    main()
