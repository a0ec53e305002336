#!/usr/bin/env python3
"""The sensitivity study of docs/reproduce.md: which unknown of the paper's catenary (and which modelling choice
of ours) moves the ideal sigma and the samples' spread, at each of the paper's speeds.

Each case is one `cwi campaign` (the release CLI) on a variant of the `china350` design: DSA380, Table 1's PSD,
the EN 50367 target mean force, 300/330/350/370 km/h, the same seeds in every case (common random numbers, so the
cases differ by their parameter, not by their samples). It writes one Markdown table per group to stdout.

    cargo build --release
    python3 scripts/sensitivity.py --cwi target/release/cwi --samples 30 --out /tmp/sensitivity

Not part of the test suite (it runs for tens of minutes); its output is pasted into docs/reproduce.md.
"""

import argparse
import copy
import json
import pathlib
import subprocess
import sys
import time

SPEEDS = "300,330,350,370"


def design(base, spans=None, **changes):
    d = copy.deepcopy(base)
    if spans is not None:
        d["spans"] = [50] * spans
    for path, value in changes.items():
        node = d
        keys = path.split("__")
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
    return d


def cases(base):
    """(group, name, design, analysis, pantograph, psd) for every case."""
    table1 = None  # the preset
    long_waves_cut = {
        "bands": [
            {"f_lo": 1.0 / 200.0, "f_hi": 0.04, "a": 6.135e-7, "b": 1.54},
            {"f_lo": 0.04, "f_hi": 0.08, "a": 4.494e-15, "b": 7.358},
            {"f_lo": 0.08, "f_hi": 2.0, "a": 2.084e-13, "b": 5.84},
        ]
    }
    # The candidate model: 24 spans, statistics over the inner 14 (700 m), a steady arm of 700 N/m.
    m = dict(spans=24, steady_arm__stiffness=700.0)
    window = "inner:5"
    out = [
        ("model", "china350 as it is: 12 spans, middle 2", design(base), "middle", "dsa380", table1),
        ("model", "12 spans, inner 8 (400 m)", design(base), "inner:2", "dsa380", table1),
        ("model", "24 spans, middle 2", design(base, spans=24), "middle", "dsa380", table1),
        ("model", "24 spans, inner 14 (700 m)", design(base, spans=24), window, "dsa380", table1),
        ("model", "12 spans, middle 2, steady arm 700 N/m", design(base, steady_arm__stiffness=700.0), "middle", "dsa380", table1),
        ("model", "candidate: 24 spans, inner 14, steady arm 700 N/m", design(base, **m), window, "dsa380", table1),
        ("parameter", "contact wire 27 kN", design(base, **m, contact_wire__tension=27000.0), window, "dsa380", table1),
        ("parameter", "contact wire 33 kN", design(base, **m, contact_wire__tension=33000.0), window, "dsa380", table1),
        ("parameter", "messenger 16 kN", design(base, **m, messenger__tension=16000.0), window, "dsa380", table1),
        ("parameter", "messenger 25 kN", design(base, **m, messenger__tension=25000.0), window, "dsa380", table1),
        ("parameter", "steady arm 2.5 kg", design(base, **m, steady_arm__mass=2.5), window, "dsa380", table1),
        ("parameter", "clamps 0.2 kg each", design(base, **m, dropper__clamp_mass_contact=0.2, dropper__clamp_mass_messenger=0.2), window, "dsa380", table1),
        ("parameter", "droppers 5e5 N/m", design(base, **m, dropper__axial__stiffness=5e5), window, "dsa380", table1),
        ("parameter", "damping x2", design(base, **m, damping__alpha=0.025, damping__beta=2e-4), window, "dsa380", table1),
        ("parameter", "damping x0.5", design(base, **m, damping__alpha=0.00625, damping__beta=5e-5), window, "dsa380", table1),
        ("parameter", "pantograph benchmark2015", design(base, **m), window, "benchmark2015", table1),
        ("parameter", "wavelengths up to 200 m only", design(base, **m), window, "dsa380", long_waves_cut),
    ]
    return out


def run_case(cwi, out, index, case, samples, seed):
    group, name, d, analysis, pantograph, psd = case
    folder = out / f"case{index:02d}"
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "design.json").write_text(json.dumps(d))
    args = [cwi, "campaign", "--catenary", str(folder / "design.json"), "--pantograph", pantograph,
            "--speeds", SPEEDS, "--samples", str(samples), "--seed", str(seed), "--analysis", analysis,
            "--out", str(folder / "study"), "--json"]
    if psd is not None:
        (folder / "psd.json").write_text(json.dumps(psd))
        args += ["--psd", str(folder / "psd.json")]
    started = time.time()
    done = subprocess.run(args, capture_output=True, text=True)
    if done.returncode != 0:
        return None, done.stderr.strip()
    return json.loads((folder / "study" / "summary.json").read_text()), time.time() - started


def row(summary):
    cells = []
    for sp in summary["speeds"]:
        q = {x["quantity"]: x for x in sp["quantities"]}
        s = q["sigma"]
        worse = lambda k: 100 * q[k]["worse_than_ideal"]["share"]
        cells.append(f"{s['ideal']:.2f} / {s['min']:.1f}-{s['max']:.1f} / {worse('sigma'):.0f}-{worse('fmax'):.0f}-{worse('fsmax'):.0f}")
    last = summary["speeds"][-1]
    e = last["exceedances"]
    cells.append(f"{100 * e['fmax_over_350_n']['share']:.1f} / {100 * e['fsmax_over_350_n']['share']:.1f}")
    return cells


def ideal_sigma(cwi, folder, d, speed):
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "design.json"
    path.write_text(json.dumps(d))
    done = subprocess.run([cwi, "simulate", "--catenary", str(path), "--pantograph", "dsa380", "--speed", str(speed),
                           "--target-force", "--analysis", "inner:4", "--json"], capture_output=True, text=True)
    if done.returncode != 0:
        return None
    return json.loads(done.stdout)["stats"]["std"]


def fit(cwi, out, base, contact_kn, messenger_kn):
    """The tensions of the 24-span, 700 N/m candidate that best give the paper's two anchors on the ideal
    catenary: sigma 31.13 N at 300 km/h (its text), and at 370 km/h a sigma of (350 - Fm) / 3 = 49.1 N, the
    value at which half of the samples' Fsmax would pass 350 N (the paper: 51 %; its samples sit close above the
    ideal). Squared relative misfit of the two, over a grid of contact-wire and messenger tensions."""
    anchors = {300: 31.13, 370: (350.0 - (0.00097 * 370 ** 2 + 70.0)) / 3.0}
    print("| contact wire (kN) | messenger (kN) | ideal sigma at 300 km/h (N) | at 370 km/h (N) | misfit |")
    print("|---|---|---|---|---|")
    best = None
    for cw in [1e3 * t for t in contact_kn]:
        for mw in [1e3 * t for t in messenger_kn]:
            d = design(base, spans=24, steady_arm__stiffness=700.0, contact_wire__tension=cw, messenger__tension=mw)
            got = {v: ideal_sigma(cwi, out / f"fit-{cw:.0f}-{mw:.0f}", d, v) for v in anchors}
            if any(g is None for g in got.values()):
                print(f"| {cw / 1e3:g} | {mw / 1e3:g} | refused | refused | - |")
                continue
            misfit = sum(((got[v] - t) / t) ** 2 for v, t in anchors.items())
            print(f"| {cw / 1e3:g} | {mw / 1e3:g} | {got[300]:.2f} | {got[370]:.2f} | {misfit:.4f} |")
            sys.stdout.flush()
            if best is None or misfit < best[0]:
                best = (misfit, cw, mw)
    print(f"\nbest: contact wire {best[1] / 1e3:g} kN, messenger {best[2] / 1e3:g} kN (misfit {best[0]:.4f})")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--cwi", default="target/release/cwi")
    p.add_argument("--samples", type=int, default=30)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", default="/tmp/sensitivity")
    p.add_argument("--only", default="", help="comma-separated case numbers (1-based) to run")
    p.add_argument("--fit", action="store_true", help="fit the tensions to the paper's anchors instead")
    p.add_argument("--contact-kn", default="26,27,28,29,30", help="contact-wire tensions of the fit's grid, kN")
    p.add_argument("--messenger-kn", default="16,17,18,19,21", help="messenger tensions of the fit's grid, kN")
    a = p.parse_args()
    base = json.loads(pathlib.Path("assets/catenaries/china350.json").read_text())
    out = pathlib.Path(a.out)
    if a.fit:
        numbers = lambda text: [float(x) for x in text.split(",")]
        fit(a.cwi, out, base, numbers(a.contact_kn), numbers(a.messenger_kn))
        return
    only = {int(x) for x in a.only.split(",") if x}
    header = "| case | " + " | ".join(f"{v} km/h: ideal sigma / samples' sigma / % worse sigma-Fmax-Fsmax" for v in SPEEDS.split(",")) + " | 370 km/h: % Fmax / Fsmax over 350 N | s |"
    group = None
    results = {}
    for i, case in enumerate(cases(base), 1):
        if only and i not in only:
            continue
        if case[0] != group:
            group = case[0]
            print(f"\n{group}s ({a.samples} samples per speed, seeds {a.seed}-{a.seed + a.samples - 1})\n")
            print(header)
            print("|" + "---|" * (len(SPEEDS.split(",")) + 3))
        summary, info = run_case(a.cwi, out, i, case, a.samples, a.seed)
        if summary is None:
            print(f"| {i}. {case[1]} | failed: {info} |")
        else:
            results[i] = (case, summary)
            print(f"| {i}. {case[1]} | " + " | ".join(row(summary)) + f" | {info:.0f} |")
        sys.stdout.flush()
    rank(results)


def rank(results, candidate=6):
    """The parameter cases ranked by how far they move the candidate's ideal sigma (largest change over the
    speeds), with the change in the samples' spread (the standard deviation of their sigma) beside it."""
    if candidate not in results:
        return
    base = results[candidate][1]["speeds"]
    sigma = lambda sp: next(q for q in sp["quantities"] if q["quantity"] == "sigma")
    rows = []
    for i, (case, summary) in results.items():
        if case[0] != "parameter":
            continue
        moves = [sigma(a)["ideal"] - sigma(b)["ideal"] for a, b in zip(summary["speeds"], base)]
        spread = [sigma(a)["std"] - sigma(b)["std"] for a, b in zip(summary["speeds"], base)]
        rows.append((max(abs(m) for m in moves), case[1], moves, spread))
    print("\nranked by the largest change of the ideal sigma over the speeds (N), against the candidate\n")
    print("| parameter | ideal sigma change at " + ", ".join(SPEEDS.split(",")) + " km/h (N) | samples' spread change (N) |")
    print("|---|---|---|")
    for _, name, moves, spread in sorted(rows, reverse=True):
        print(f"| {name} | " + ", ".join(f"{m:+.2f}" for m in moves) + " | " + ", ".join(f"{d:+.2f}" for d in spread) + " |")


if __name__ == "__main__":
    main()
