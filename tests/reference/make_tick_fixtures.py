#!/usr/bin/env python3
"""Tick positions from matplotlib's MaxNLocator (steps 1, 2, 2.5, 5, 10, as its AutoLocator), the
reference for cacc::plot::nice_ticks: nice_ticks.csv, one range per line,
`vmin;vmax;nbins;integer;tick tick ...` (the ticks inside [vmin, vmax], repr'd).
Run with Debian's python3-matplotlib: /usr/bin/python3 make_tick_fixtures.py"""
import os

import matplotlib
from matplotlib.ticker import MaxNLocator

ranges = [
    (0, 1, 5, False), (0.13, 0.87, 5, False), (-3.7, 12.2, 5, False), (0, 29.9, 8, False),
    (0.0123, 0.0456, 4, False), (-0.5, 0.5, 4, False), (1e-6, 3e-6, 5, False),
    (0.5, 1.7, 5, False), (1000, 1001, 5, False), (-250, -30, 6, False), (0, 300, 15, False),
    (17.5, 19.25, 6, False), (0.82, 0.84, 4, False), (2.3, 2.3001, 4, False),
    (1, 40, 8, True), (1, 3, 8, True), (1, 200, 8, True), (1, 27, 6, True), (0, 1, 5, True),
    (-12.5, 130.2, 7, False), (3.14159, 2718.28, 6, False), (5, 6, 3, False),
]

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "nice_ticks.csv")
with open(out, "w") as f:
    f.write("# matplotlib %s MaxNLocator(nbins, steps=[1, 2, 2.5, 5, 10], integer); "
            "ticks inside [vmin, vmax]\n" % matplotlib.__version__)
    for lo, hi, n, integer in ranges:
        loc = MaxNLocator(nbins=n, steps=[1, 2, 2.5, 5, 10], integer=integer)
        ticks = [t for t in loc.tick_values(lo, hi) if lo - 1e-12 * abs(hi - lo) <= t <= hi + 1e-12 * abs(hi - lo)]
        f.write("%r;%r;%d;%d;%s\n" % (float(lo), float(hi), n, int(integer),
                                     " ".join(repr(float(t)) for t in ticks)))
print("wrote", out)
