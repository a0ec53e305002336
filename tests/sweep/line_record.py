#!/usr/bin/env python3
"""A measured contact-wire record made apart from the project's own generator, for the residual-loop sweeps.

    python3 tests/sweep/line_record.py '{"span": 55, "n": 55, "first": 5, "interval": 9, "out": "r.csv"}'

Standard library only, seeded. CI never runs this script; the figures in docs/validation.md that name a
"Python generator" come from it (through sweep.py), so they can be made again from a clone.

The wire is held at its supports (registration points) and droppers and hangs between neighbouring held points
as a string under its tension (a parabola, sag w a b / 2T at distances a and b from them). The held heights
follow an AR(1) sequence (0.9 from point to point, `rough` m of innovation); white sensor noise is added.

Arguments (one JSON object):
- seed (1); spans (a list of span lengths, m) or span (55) and n (55 spans);
- first (5 m): a span's first and last droppers stand this far from its supports; interval (9 m): the droppers
  between them are spread evenly, round((span - 2 first) / interval) + 1 of them; firsts and intervals (lists,
  one a span) give each span its own;
- dx (0.25 m): sampling; noise (1e-3 m); rough (1.5e-3 m);
- tension (30000 N), tension_to (the tension at the record's end: a gradient along it);
- mass [x m, kg]: a point load on the wire at x, clamped between the held points either side;
- offset_mm: every support held this much above the heights sequence (a registration offset);
- shift [span, dropper, m]: that dropper (both counted from 0) stands this far from its place along the line (an
  installation error in one span; the others stay);
- kink [x m, mm, half-width m]: the wire bent at x, this much above (or below) the string between its held
  points, falling linearly to nothing over the half-width either side (a wire kinked in installation);
- wave [from m, to m, wavelength m, mm]: a sinusoidal waviness of the wire itself between from and to, with its
  amplitude raised and lowered over one wavelength at each end (a wire that kept its drum's set);
- step [x m, mm]: every height from x on reads this much more (a sensor whose zero moved);
- jitter (0 m): each sample is taken up to this far either side of its place on the grid, uniformly (uneven
  chainage, as a car that samples by time or by an odometer gives; the chainage written is where it was taken;
  drawn from a generator of its own, so a record's wire is the same with or without it);
- gaps: [[from, to, "blank" | "cut"], ...] (m of written chainage): no height there, its rows written with an
  empty height or left out (a sensor that loses the wire; the wire and noise drawn are the same without them);
- out: the CSV written (chainage [m], height [mm], from chainage 10 m).
"""
import json
import math
import random
import sys


def make(a):
    rng = random.Random(a.get("seed", 1))
    spans = a.get("spans") or [a.get("span", 55.0)] * a.get("n", 55)
    first, interval, dx = a.get("first", 5.0), a.get("interval", 9.0), a.get("dx", 0.25)
    noise, rough = a.get("noise", 1e-3), a.get("rough", 1.5e-3)
    t0 = a.get("tension", 30000.0)
    t1 = a.get("tension_to", t0)
    w = 1.35 * 9.81
    firsts = a.get("firsts") or [first] * len(spans)
    intervals = a.get("intervals") or [interval] * len(spans)
    held, kind, kind_spans = [0.0], ["s"], []
    for s, first, interval in zip(spans, firsts, intervals):
        x0 = held[-1]
        nd = round((s - 2 * first) / interval) + 1
        shift = a.get("shift")
        for k in range(nd):
            moved = shift[2] if shift and shift[0] == len(kind_spans) and shift[1] == k else 0.0
            held.append(x0 + first + k * (s - 2 * first) / (nd - 1) + moved)
            kind.append("d")
        kind_spans.append(s)
        held.append(x0 + s)
        kind.append("s")
    e, h = 0.0, []
    for k in kind:
        e = 0.9 * e + rough * rng.gauss(0, 1)
        h.append(e + (a.get("offset_mm", 0.0) * 1e-3 if k == "s" else 0.0))
    length = held[-1] - 20.0
    rows = ["chainage [m],height [mm]"]
    j = 0
    mass = a.get("mass")
    jitter, shake = a.get("jitter", 0.0), random.Random(a.get("seed", 1) + 7919)
    for i in range(int(length / dx)):
        x = 10.0 + i * dx + jitter * shake.uniform(-1, 1)
        while held[j + 1] < x:
            j += 1
        lo, hi = held[j], held[j + 1]
        tension = t0 + (t1 - t0) * x / held[-1]
        t = (x - lo) / (hi - lo)
        z = h[j] * (1 - t) + h[j + 1] * t - w * (x - lo) * (hi - x) / (2 * tension)
        if mass and lo <= mass[0] <= hi:
            p, c = mass[1] * 9.81, mass[0]
            z -= (p * (x - lo) * (hi - c) if x <= c else p * (c - lo) * (hi - x)) / (tension * (hi - lo))
        kink = a.get("kink")
        if kink:
            z += kink[1] * 1e-3 * max(0.0, 1.0 - abs(x - kink[0]) / kink[2])
        wave = a.get("wave")
        if wave and wave[0] <= x <= wave[1]:
            edge = min(x - wave[0], wave[1] - x, wave[2]) / wave[2]
            z += wave[3] * 1e-3 * edge * math.sin(2 * math.pi * (x - wave[0]) / wave[2])
        step = a.get("step")
        if step and x >= step[0]:
            z += step[1] * 1e-3
        z += noise * rng.gauss(0, 1)
        gap = next((g for g in a.get("gaps", []) if g[0] <= x < g[1]), None)
        if gap is None:
            rows.append(f"{x:.3f},{(5.3 + z) * 1e3:.2f}")
        elif gap[2] == "blank":
            rows.append(f"{x:.3f},")
    with open(a["out"], "w") as f:
        f.write("\n".join(rows) + "\n")
    return len(rows) - 1


if __name__ == "__main__":
    args = json.loads(sys.argv[1])
    print(args["out"], make(args), "rows")
