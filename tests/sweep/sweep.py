#!/usr/bin/env python3
"""Sweeps of the residual loop over records made by line_record.py (not the project's generator).

    python3 tests/sweep/sweep.py one [COUNT [START]]       # one layout a record (80 records: seeds 1000-1079)
    python3 tests/sweep/sweep.py changes [COUNT [START]]   # the layout changes along the record (seeds 2000+)
    python3 tests/sweep/sweep.py uneven [COUNT [START]]    # `one`'s records sampled at uneven chainage
    python3 tests/sweep/sweep.py gaps [COUNT [START]]      # `one`'s records with stretches not measured
    python3 tests/sweep/sweep.py unknown [COUNT [START]]   # one effect the catalogue lacks (seeds 5000+)
    python3 tests/sweep/sweep.py varying [COUNT [START]]   # spans that vary from one to the next (seeds 6000+)

Each record is diagnosed with `cwi diagnose FILE --catenary china350 --no-contact-force --json` (the binary in
$CWI, default target/release/cwi under $CARGO_TARGET_DIR or the repo) and one line a record is printed: what was
made, whether the layout found is the one made, what was claimed, how much was left unexplained, the geometry
level's systematic misfit before and after, and each claim's misfit over its reach before and after it. The last
line counts them. Records go to a temporary folder. Standard library only; CI never runs this script.

`one`: a span of 45-70 m, the first dropper 2.5-6 m from its support, 5.5-10.5 m between droppers, sampling
0.1-0.5 m, 0.5-1.5 mm of noise; nothing, or one effect: a registration offset of -12 to +14 mm, a mass of 8-16 kg
between droppers, or the wire at 0.85-0.95 of the declared 30 kN.

`uneven`: the records of `one`, each sample taken up to 2, 5 or 10 % of the interval either side of its place
on the grid (drawn per record from seed 3000 + i), the chainage written where it was taken: the import resamples.

`gaps`: the records of `one`, each with one to three stretches of 2.5-150 m without heights (drawn per record
from seed 4000 + i; blank heights or rows left out; none within two spans of a mass, which it would hide).

`unknown`: `one`'s kind of layout (drawn from seed 5000 + i) with one effect that is not in the diagnosis's
catalogue: a wire kinked at a point (3-6 mm up or down over 0.4-1.5 m either side), a sinusoidal waviness of the
wire (1.5-4 m wavelength, 0.6-1.5 mm, over 100-400 m), one dropper standing 1.5-3 m from its place in one span,
a step of 3-6 mm in the heights from some point on, or the tension falling from 30 to 25.5-27 kN along the record
(a gradient; the catalogue's tension is one a section). What is wanted is the honest answer: the stretch reported
unexplained where the effect is (UNEXPLAINED AT), nothing claimed there; a tension for the gradient is right too
(TENSION, its mean; TENSION VARYING when the report also says it varies along the section). A claim of a
catalogue effect within a span of it is a guess (CLAIMED); nothing reported there at all is
MISSED. A claim elsewhere on the record is counted on its line as a false claim.

`varying`: no effect; each span drawn about a span of 45-70 m, up to 0.5, 1, 2 or 3 m either side (a line on
curves and near structures), each with its droppers as designers set them (the first and last 2.5-6 m from the
supports, the others evenly between, their count rounded from the interval). LAYOUT OK as for `one`, with the
mean of the spans made and their most common dropper count; a refused record is counted apart (REFUSED).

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


def unknown(i):
    r = random.Random(5000 + i)
    span = r.choice(SPANS)
    first = r.choice([2.5, 3.5, 4.5, 5.0, 6.0])
    interval = r.choice([5.5, 7.0, 8.0, 9.0, 10.5])
    nd = droppers(span, first, interval)
    gap = (span - 2 * first) / (nd - 1)
    c = dict(seed=i, span=span, first=first, interval=interval, dx=r.choice([0.1, 0.25, 0.5]),
             noise=r.choice([0.5e-3, 1e-3, 1.5e-3]), n=int(3000 / span))
    eff = r.choice(["kink", "wave", "shift", "step", "gradient"])
    s = r.randrange(10, c["n"] - 10)
    k = r.randrange(0, nd - 1)
    if eff == "kink":
        c["kink"] = [s * span + first + k * gap + gap * r.uniform(0.25, 0.75), r.choice([-6, -4, -3, 3, 4, 6]),
                     r.choice([0.4, 0.8, 1.5])]
        where, made = [c["kink"][0]], f"kink {c['kink'][1]} mm/{c['kink'][2]} m@{c['kink'][0]:.1f}"
    elif eff == "wave":
        a = s * span + r.uniform(0, span)
        c["wave"] = [a, a + r.choice([100, 200, 400]), r.choice([1.5, 2.5, 4.0]), r.choice([0.6, 1.0, 1.5])]
        where = [c["wave"][0], c["wave"][1]]
        made = f"wave {c['wave'][3]} mm/{c['wave'][2]} m {c['wave'][0]:.0f}-{c['wave'][1]:.0f}"
    elif eff == "shift":
        c["shift"] = [s, k + 1 if k + 1 < nd - 1 else k, r.choice([-3.0, -2.0, -1.5, 1.5, 2.0, 3.0])]
        where = [s * span + first + c["shift"][1] * gap + c["shift"][2]]
        made = f"shift dropper {c['shift'][1]} of span {s} by {c['shift'][2]} m@{where[0]:.1f}"
    elif eff == "step":
        c["step"] = [s * span + r.uniform(0, span), r.choice([-6, -4, -3, 3, 4, 6])]
        where, made = [c["step"][0]], f"step {c['step'][1]} mm@{c['step'][0]:.1f}"
    else:
        c["tension"], c["tension_to"] = 30000.0, r.choice([25500.0, 26000.0, 27000.0])
        where, made = [], f"gradient 30000-{c['tension_to']:.0f} N"
    c["eff"], c["where"] = eff, where
    made = f"{eff:8s} span {span} first {first} int {interval} nd {nd} dx {c['dx']} " \
           f"noise {c['noise'] * 1e3:.1f} {made}"
    return c, made, [(0.0, span * c["n"], span, nd)]


def varying(i):
    r = random.Random(6000 + i)
    span = r.choice(SPANS)
    first = r.choice([2.5, 3.5, 4.5, 5.0, 6.0])
    interval = r.choice([5.5, 7.0, 8.0, 9.0, 10.5])
    spread = r.choice([0.5, 1.0, 2.0, 3.0])
    n = int(3000 / span)
    spans = [round(span + r.uniform(-spread, spread), 1) for _ in range(n)]
    c = dict(seed=i, spans=spans, first=first, interval=interval, dx=r.choice([0.1, 0.25, 0.5]),
             noise=r.choice([0.5e-3, 1e-3, 1.5e-3]), eff="none")
    counts = [droppers(s, first, interval) for s in spans]
    nd = max(set(counts), key=counts.count)
    made = f"varying span {span}+-{spread} first {first} int {interval} nd {nd} dx {c['dx']} " \
           f"noise {c['noise'] * 1e3:.1f}"
    return c, made, [(0.0, sum(spans), sum(spans) / n, nd)]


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
    c.pop("where", None)
    if "stretches" in c:
        st = c.pop("stretches")
        c["spans"] = [s["span"] for s in st for _ in range(s["n"])]
        c["firsts"] = [s["first"] for s in st for _ in range(s["n"])]
        c["intervals"] = [s["interval"] for s in st for _ in range(s["n"])]
    line_record.make(c)


def run(kind, i, folder):
    c, made, stretches = {"one": one, "uneven": uneven, "gaps": gaps, "changes": changes,
                         "unknown": unknown, "varying": varying}[kind](i)
    path = os.path.join(folder, f"r{i}.csv")
    write(c, path)
    p = subprocess.run([binary(), "diagnose", path, "--catenary", "china350", "--no-contact-force", "--json"],
                       capture_output=True, text=True)
    if p.returncode != 0:
        return i, made, "REFUSED", p.stderr.strip()[:200]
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
    if "stretches" in c:
        spans = [s["span"] for s in c["stretches"] for _ in range(s["n"])]
    else:
        spans = c.get("spans") or [c["span"]] * c["n"]
    for span in spans:
        x += span
        made_supports.append(x)
    off = sorted(min(abs(s - m) for m in made_supports) for s in lay.get("supports_m", []) if lo <= s <= hi)
    supports = f"supports off {off[len(off) // 2]:.2f}/{off[-1]:.2f} m" if off else "no supports reported"
    unexplained = [u for u in d["unexplained"] if u["shape"] != "layout_change"]
    right = bool(inside) and lay["droppers_per_span"] == inside[0][3] and abs(lay["span_m"] - inside[0][2]) < 0.3
    placed = bool(off) and off[len(off) // 2] < 1.0
    verdict = "LAYOUT OK" if right and placed else f"LAYOUT BAD span {lay['span_m']:.2f} nd {lay['droppers_per_span']}"
    if kind == "unknown":
        verdict = answer_to_unknown(c, d, stretches[0][2]) + ("" if right and placed else f" ({verdict})")
    geometry = d["geometry"]
    return i, made, verdict, (f"diagnosed {lo:.0f}-{hi:.0f} m, {lay['support_evidence']}, {supports} | "
                              f"{'; '.join(effects) or '-'} | unexplained {len(unexplained)} | "
                              f"geometry {geometry['before']:.3f} -> {geometry['after']:.3f} mm | "
                              + "; ".join(f"{e['kind']} {e['local_error_before_mm']:.2f}->{e['local_error_after_mm']:.2f}"
                                          for e in d["effects"]))


def answer_to_unknown(c, d, span):
    """How the report answers an effect outside the catalogue (see `unknown` above)."""
    where = c["where"]
    if not where:  # the gradient: the whole record
        if any(e["kind"] == "tension" for e in d["effects"]):
            return "TENSION VARYING" if any(u["shape"] == "tension_varies" for u in d["unexplained"]) else "TENSION"
        return "UNEXPLAINED AT" if d["unexplained"] else "MISSED"
    lo, hi = min(where) - span, max(where) + span
    near = lambda xs: any(lo <= x <= hi for x in xs) or (len(xs) >= 2 and xs[0] <= lo and hi <= xs[-1])
    if any(near(e["locations_m"]) for e in d["effects"]):
        return "CLAIMED " + ",".join(sorted({e["kind"] for e in d["effects"] if near(e["locations_m"])}))
    if any(near(u["locations_m"]) for u in d["unexplained"]):
        return "UNEXPLAINED AT"
    return "MISSED"


def main():
    kind = sys.argv[1] if len(sys.argv) > 1 else "one"
    if kind not in ("one", "uneven", "gaps", "changes", "unknown", "varying"):
        sys.exit("usage: sweep.py one|uneven|gaps|changes|unknown|varying [COUNT [START]]")
    count = int(sys.argv[2]) if len(sys.argv) > 2 else 80
    start = int(sys.argv[3]) if len(sys.argv) > 3 else 0
    tally = {}
    with tempfile.TemporaryDirectory() as folder, ThreadPoolExecutor(2) as pool:
        for i, made, verdict, rest in pool.map(lambda i: run(kind, i, folder), range(start, start + count)):
            print(f"{i:3d} {made} | {verdict} | {rest}", flush=True)
            key = verdict.split(" (")[0].split(" span")[0]
            tally[key] = tally.get(key, 0) + 1
    print("; ".join(f"{k}: {v}" for k, v in sorted(tally.items())))


if __name__ == "__main__":
    main()
