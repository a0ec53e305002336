#!/usr/bin/env python3
"""Side-by-side PSD benchmark: statsmodels Yule-Walker (order 100) + its PSD on MATLAB's grid, scipy Welch (1024)
and three log-log band fits, against `cwi bench psd` on the same 20 000-sample history.

    cargo build --release && python3 tests/bench/psd_vs_python.py     # CWI_BIN=path/to/cwi for another target dir

Like for like: by default both sides run Yule-Walker (the issue's reference work); `--burg` runs Burg on both
sides (our default estimate since issue 4's round trip). The default pipeline against the issue's Python work is
the Burg line of ours against the Yule-Walker line of theirs.

Not run by CI (it needs statsmodels and scipy); the figures go to docs/perf.md.
"""
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.signal import welch
from scipy.stats import linregress
from statsmodels.regression.linear_model import burg, yule_walker

CWI = os.environ.get("CWI_BIN", os.path.join(os.path.dirname(__file__), "..", "..", "target", "release", "cwi"))
DX = 0.25


def python_side(x, use_burg=False):
    if use_burg:
        rho, sigma2 = burg(x, order=100, demean=True)
        sigma = np.sqrt(sigma2)
    else:
        rho, sigma = yule_walker(x, order=100, method="mle")
    nfft = max(256, 1 << (len(x) - 1).bit_length())
    a = np.fft.rfft(np.concatenate(([1.0], -rho)), nfft)
    f = np.arange(nfft // 2 + 1) / (nfft * DX)
    psd = 2 * sigma**2 * DX / np.abs(a) ** 2
    psd[0] /= 2
    psd[-1] /= 2
    welch(x, fs=1 / DX, window="hann", nperseg=1024)
    for sel in [(f > 0) & (f <= 0.04), (f > 0.04) & (f < 0.08), f >= 0.08]:
        linregress(np.log(f[sel]), np.log(psd[sel]))


def main():
    path = os.path.join(tempfile.gettempdir(), "cwi-psd-20000.txt")
    subprocess.run([CWI, "bench", "psd", "--repeat", "1", "--write-signal", path], check=True, capture_output=True)
    x = np.loadtxt(path)
    ours, theirs = [], []
    for _ in range(5):
        method = "burg" if "--burg" in sys.argv else "yule-walker"
        out = subprocess.run(
            [CWI, "bench", "psd", "--repeat", "50", "--method", method], check=True, capture_output=True, text=True
        ).stdout
        ours.append(float(re.search(r"median ([0-9.]+) ms", out).group(1)))
        runs = []
        for _ in range(50):
            t = time.perf_counter()
            python_side(x, use_burg="--burg" in sys.argv)
            runs.append(1e3 * (time.perf_counter() - t))
        theirs.append(statistics.median(runs))
    o, p = statistics.median(ours), statistics.median(theirs)
    which = "Burg" if "--burg" in sys.argv else "Yule-Walker"
    print(f"cwi ({which}): median {o:.2f} ms; statsmodels ({which}) + scipy: median {p:.2f} ms; ratio {p / o:.2f}x")


if __name__ == "__main__":
    main()
