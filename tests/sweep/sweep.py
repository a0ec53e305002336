#!/usr/bin/env python3
"""Sweeps of the residual loop over records made by line_record.py (not the project's generator).

    python3 tests/sweep/sweep.py one [COUNT [START]]       # one layout a record (80 records: seeds 1000-1079)
    python3 tests/sweep/sweep.py changes [COUNT [START]]   # the layout changes along the record (seeds 2000+)
    python3 tests/sweep/sweep.py uneven [COUNT [START]]    # `one`'s records sampled at uneven chainage
    python3 tests/sweep/sweep.py gaps [COUNT [START]]      # `one`'s records with stretches not measured

Each record is diagnosed with `cwi diagnose FILE --catenary china350 --no-contact-force --json` (the binary in
$CWI, default target/release/cwi under $CARGO_TARGET_DIR or the repo) and one line a record is printed: what was
made, whether the layout found is the one made, what was claimed and how much was left unexplained. The last
line counts them. Records go to a temporary folder. Standard library only; CI never runs this script.

`one`: a span of 45-70 m, the first dropper 2.5-6 m from its support, 5.5-10.5 m between droppers, sampling
0.1-0.5 m, 0.5-1.5 mm of noise; nothing, or one effect: a registration offset of -12 to +14 mm, a mass of 8-16 kg
between droppers, or the wire at 0.85-0.95 of the declared 30 kN.

`uneven`: the records of `one`, each sample taken up to 2, 5 or 10 % of the interval either side of its place
on the grid (drawn per record from seed 3000 + i), the chainage written where it was taken: the import resamples.

`gaps`: the records of `one`, each with one to three stretches of 2.5-150 m without heights (drawn per record
from seed 4000 + i; blank heights or rows left out; none within two spans of a mass, which it would hide).

`changes`: two or three stretches of 0.7-2 km, each of its own span (neighbours 5 m or more apart) and, on one
record in three, its own first dropper and interval; nothing, a mass in the longest stretch or a tension over the
whole record. LAYOUT OK when the stretch diagnosed lies within one made stretch (a span's slack at each edge)
and has that stretch's span (within 0.3 m) and dropper count; a refused record is counted apart.

Each line also gives how far the supports the report places inside the stretch diagnosed lie from the nearest
made one: the median and the largest, m. A layout of the right span and count whose median is 1 m or more (its
supports on droppers) is laid out wrong too.
"""
import json
import os
import random
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import line_record  # noqa: E402

SPANS = [45, 48, 50, 55, 60, 65, 70]


def binary():
    if "CWI" in os.environ:
        return os.environ["CWI"]
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(HERE, "..", "..", "target"))
    return os.path.join(target, "release", "cwi")


def droppers(span, first, interval):
    return round((span - 2 * first) / interval) + 1


def one(i):
    r = random.Random(1000 + i)
    span = r.choice(SPANS)
    first = r.choice([2.5, 3.5, 4.5, 5.0, 6.0])
    interval = r.choice([5.5, 7.0, 8.0, 9.0, 10.5])
    c = dict(seed=i, span=span, first=first, interval=interval, dx=r.choice([0.1, 0.25, 0.5]),
             noise=r.choice([0.5e-3, 1e-3, 1.5e-3]), n=int(3000 / span))
    eff = r.choice(["none", "none", "offset", "mass", "tension"])
    if eff == "offset":
        c["offset_mm"] = r.choice([-12, -8, 6, 10, 14])
    if eff == "mass":
        s = r.randrange(10, c["n"] - 10)
        nd = droppers(span, first, interval)
        k = r.randrange(0, nd - 1)
        gap = (span - 2 * first) / (nd - 1)
        c["mass"] = [s * span + first + k * gap + gap * r.uniform(0.3, 0.7), r.choice([8, 12, 16])]
    if eff == "tension":
        c["tension"] = 30000 * r.choice([0.85, 0.9, 0.95])
    c["eff"] = eff
    made = f"{eff:7s} span {span} first {first} int {interval} nd {droppers(span, first, interval)} " \
           f"dx {c['dx']} noise {c['noise'] * 1e3:.1f}"
    made += f" off {c['offset_mm']}" if "offset_mm" in c else ""
    made += f" mass {c['mass'][1]}@{c['mass'][0]:.1f}" if "mass" in c else ""
    made += f" T {c['tension']:.0f}" if "tension" in c else ""
    stretches = [(0.0, span * c["n"], span, droppers(span, first, interval))]
    return c, made, stretches


def uneven(i):
    c, made, stretches = one(i)
    c["jitter"] = c["dx"] * random.Random(3000 + i).choice([0.02, 0.05, 0.1])
    return c, made + f" jitter {c['jitter']:.3f}", stretches


def gaps(i):
    c, made, stretches = one(i)
    r = random.Random(4000 + i)
    length, span = stretches[0][1], stretches[0][2]
    c["gaps"], count = [], r.choice([1, 2, 3])
    while len(c["gaps"]) < count:
        size = r.choice([2.5, 4, 6, 10, 25, 60, 150])
        a = 10 + r.uniform(2 * span, length - 2 * span - size)
        if "mass" in c and a - 2 * span < c["mass"][0] < a + size + 2 * span:
            continue
        c["gaps"].append([round(a, 2), round(a + size, 2), r.choice(["blank", "cut"])])
    return c, made + " gaps " + " ".join(f"{g[0]:.0f}+{g[1] - g[0]:g}{g[2][0]}" for g in c["gaps"]), stretches


def changes(i):
    r = random.Random(2000 + i)
    first = r.choice([3.5, 4.5, 5.0, 6.0])
    interval = r.choice([7.0, 8.0, 9.0, 10.0])
    own_droppers = r.random() < 1 / 3
    spans, stretches, x = [], [], 0.0
    for _ in range(r.choice([2, 3])):
        span = r.choice([s for s in SPANS if not stretches or abs(s - stretches[-1][2]) >= 5])
        f, iv = (r.choice([3.5, 4.5, 5.0, 6.0]), r.choice([7.0, 8.0, 9.0, 10.0])) if own_droppers else (first, interval)
        n = max(1, round(r.uniform(700, 2000) / span))
        stretches.append((x, x + n * span, span, droppers(span, f, iv), f, iv))
        spans.extend([span] * n)
        x += n * span
    c = dict(seed=i, dx=r.choice([0.1, 0.25, 0.5]), noise=r.choice([0.5e-3, 1e-3, 1.5e-3]))
    # line_record takes one first dropper and interval: stretches of their own are written one by one.
    c["stretches"] = [dict(first=s[4], interval=s[5], n=round((s[1] - s[0]) / s[2]), span=s[2]) for s in stretches]
    eff = r.choice(["none", "mass", "tension"])
    if eff == "mass":
        a, b, span, nd, f, iv = max(stretches, key=lambda s: s[1] - s[0])
        s = r.randrange(2, round((b - a) / span) - 2)
        gap = (span - 2 * f) / (nd - 1)
        c["mass"] = [a + s * span + f + r.randrange(0, nd - 1) * gap + gap * r.uniform(0.3, 0.7), r.choice([10, 14])]
    if eff == "tension":
        c["tension"] = 30000 * r.choice([0.85, 0.9])
    c["eff"] = eff
    made = f"{eff:7s} dx {c['dx']} noise {c['noise'] * 1e3:.1f} " + " | ".join(
        f"{s[0]:.0f}-{s[1]:.0f} m: {s[2]} m, {s[3]} dr ({s[4]}/{s[5]})" for s in stretches)
    made += f" mass {c['mass'][1]}@{c['mass'][0]:.1f}" if "mass" in c else ""
    made += f" T {c['tension']:.0f}" if "tension" in c else ""
    return c, made, [s[:4] for s in stretches]


def write(c, path):
    c = dict(c, out=path)
    if "stretches" in c:
        st = c.pop("stretches")
        c["spans"] = [s["span"] for s in st for _ in range(s["n"])]
        c["firsts"] = [s["first"] for s in st for _ in range(s["n"])]
        c["intervals"] = [s["interval"] for s in st for _ in range(s["n"])]
    line_record.make(c)


def run(kind, i, folder):
    c, made, stretches = {"one": one, "uneven": uneven, "gaps": gaps, "changes": changes}[kind](i)
    path = os.path.join(folder, f"r{i}.csv")
    write(c, path)
    p = subprocess.run([binary(), "diagnose", path, "--catenary", "china350", "--no-contact-force", "--json"],
                       capture_output=True, text=True)
    if p.returncode != 0:
        return i, made, "refused", p.stderr.strip()[:200]
    d = json.loads(p.stdout)
    lay = d["layout"]
    with open(path) as f:
        rows = f.read().splitlines()
    first_x, last_x = float(rows[1].split(",")[0]), float(rows[-1].split(",")[0])
    lo, hi = first_x, last_x
    for a, b in d["left_out_m"]:
        if a <= lo + 1:
            lo = max(lo, b)
        if b >= hi - 1:
            hi = min(hi, a)
    inside = [s for s in stretches if s[0] - s[2] <= lo and hi <= s[1] + s[2]]
    effects = []
    for e in d["effects"]:
        p0 = e["params"][0]
        effects.append(f"{e['kind']}({p0['name']}={p0['value']:.4g} [{p0['lo']:.3g},{p0['hi']:.3g}] "
                       f"@{[round(x) for x in e['locations_m']][:3]})")
    # Where the supports were made (line_record holds the wire at 0 and at each span's end) against where the
    # report puts them, inside the stretch diagnosed: the median and the largest distance to the nearest.
    made_supports, x = [0.0], 0.0
    spans = [s["span"] for s in c["stretches"] for _ in range(s["n"])] if "stretches" in c else [c["span"]] * c["n"]
    for span in spans:
        x += span
        made_supports.append(x)
    off = sorted(min(abs(s - m) for m in made_supports) for s in lay.get("supports_m", []) if lo <= s <= hi)
    supports = f"supports off {off[len(off) // 2]:.2f}/{off[-1]:.2f} m" if off else "no supports reported"
    unexplained = [u for u in d["unexplained"] if u["shape"] != "layout_change"]
    right = bool(inside) and lay["droppers_per_span"] == inside[0][3] and abs(lay["span_m"] - inside[0][2]) < 0.3
    placed = bool(off) and off[len(off) // 2] < 1.0
    verdict = "LAYOUT OK" if right and placed else f"LAYOUT BAD span {lay['span_m']:.2f} nd {lay['droppers_per_span']}"
    return i, made, verdict, (f"diagnosed {lo:.0f}-{hi:.0f} m, {lay['support_evidence']}, {supports} | "
                              f"{'; '.join(effects) or '-'} | unexplained {len(unexplained)}")


def main():
    kind = sys.argv[1] if len(sys.argv) > 1 else "one"
    if kind not in ("one", "uneven", "gaps", "changes"):
        sys.exit("usage: sweep.py one|uneven|gaps|changes [COUNT [START]]")
    count = int(sys.argv[2]) if len(sys.argv) > 2 else 80
    start = int(sys.argv[3]) if len(sys.argv) > 3 else 0
    tally = {}
    with tempfile.TemporaryDirectory() as folder, ThreadPoolExecutor(2) as pool:
        for i, made, verdict, rest in pool.map(lambda i: run(kind, i, folder), range(start, start + count)):
            print(f"{i:3d} {made} | {verdict} | {rest}", flush=True)
            key = verdict.split(" span")[0]
            tally[key] = tally.get(key, 0) + 1
    print("; ".join(f"{k}: {v}" for k, v in sorted(tally.items())))


if __name__ == "__main__":
    main()
