#!/usr/bin/env python3
"""Plot columns of a kanesim run's CSV against t as an SVG (Python's standard library only).

    plot_loads.py RUN.csv OUT.svg COLUMN [COLUMN ...] [--title TEXT] [--ylabel TEXT]

One line a column, axes with round ticks, a legend; the numbers are the CSV's.
apps/scenes/img/make.sh draws the reaction-load plot of the scene reference with it.
"""
import csv
import math
import sys
from xml.sax.saxutils import escape

COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"]
WIDTH, HEIGHT = 720, 380
LEFT, RIGHT, TOP, BOTTOM = 70, 150, 40, 50  # margins around the plot area


def ticks(lo, hi, n=6):
    """Round tick values covering [lo, hi], about n of them."""
    if hi <= lo:
        lo, hi = lo - 1, hi + 1
    raw = (hi - lo) / n
    mag = 10 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)
    first = math.floor(lo / step) * step
    out, v = [], first
    while v <= hi + step * 1e-9:
        out.append(round(v, 12))
        v += step
    if out[-1] < hi:
        out.append(round(out[-1] + step, 12))
    return out, step


def label(v, step):
    """Tick text with as many decimals as the step needs."""
    d = max(0, math.ceil(-math.log10(step) - 1e-9))
    if round(step * 10 ** d, 9) % 1:
        d += 1
    return "%.*f" % (d, v)


def main(argv):
    args, title, ylabel = [], "", ""
    it = iter(argv)
    for a in it:
        if a == "--title":
            title = next(it)
        elif a == "--ylabel":
            ylabel = next(it)
        else:
            args.append(a)
    if len(args) < 3:
        sys.exit("usage: plot_loads.py RUN.csv OUT.svg COLUMN [COLUMN ...] [--title T] [--ylabel L]")
    run, out, names = args[0], args[1], args[2:]
    with open(run) as f:
        rows = list(csv.reader(f))
    head = rows[0]
    for n in ["t"] + names:
        if n not in head:
            sys.exit("error: %s: no column '%s'" % (run, n))
    cols = {n: [float(r[head.index(n)]) for r in rows[1:]] for n in ["t"] + names}
    t = cols["t"]
    ys = [v for n in names for v in cols[n]]
    xt, xs = ticks(min(t), max(t))
    yt, ystep = ticks(min(ys), max(ys))
    x0, x1, y0, y1 = xt[0], xt[-1], yt[0], yt[-1]
    pw, ph = WIDTH - LEFT - RIGHT, HEIGHT - TOP - BOTTOM

    def px(x): return LEFT + (x - x0) / (x1 - x0) * pw

    def py(y): return TOP + (y1 - y) / (y1 - y0) * ph
    svg = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" viewBox="0 0 %d %d" '
           'font-family="sans-serif" font-size="13">' % (WIDTH, HEIGHT, WIDTH, HEIGHT),
           '<rect width="100%" height="100%" fill="#ffffff"/>']
    for v in xt:
        svg.append('<line x1="%.1f" y1="%d" x2="%.1f" y2="%d" stroke="#e4e4e4"/>' % (px(v), TOP, px(v), TOP + ph))
        svg.append('<text x="%.1f" y="%d" text-anchor="middle">%s</text>' % (px(v), TOP + ph + 18, label(v, xs)))
    for v in yt:
        svg.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#e4e4e4"/>' % (LEFT, py(v), LEFT + pw, py(v)))
        svg.append('<text x="%d" y="%.1f" text-anchor="end">%s</text>' % (LEFT - 6, py(v) + 4, label(v, ystep)))
    if y0 < 0 < y1:
        svg.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#888"/>' % (LEFT, py(0), LEFT + pw, py(0)))
    svg.append('<rect x="%d" y="%d" width="%d" height="%d" fill="none" stroke="#444"/>' % (LEFT, TOP, pw, ph))
    for k, n in enumerate(names):
        c = COLOURS[k % len(COLOURS)]
        dash = ' stroke-dasharray="6 4"' if k >= len(COLOURS) else ""
        pts = " ".join("%.2f,%.2f" % (px(a), py(b)) for a, b in zip(t, cols[n]))
        svg.append('<polyline fill="none" stroke="%s" stroke-width="1.8"%s points="%s"/>' % (c, dash, pts))
        ly = TOP + 14 + 20 * k
        svg.append('<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="%s" stroke-width="2.5"/>' %
                   (LEFT + pw + 14, ly - 4, LEFT + pw + 38, ly - 4, c))
        svg.append('<text x="%d" y="%d">%s</text>' % (LEFT + pw + 44, ly, escape(n)))
    svg.append('<text x="%.1f" y="%d" text-anchor="middle">t (s)</text>' % (LEFT + pw / 2, HEIGHT - 12))
    if ylabel:
        svg.append('<text transform="translate(18 %.1f) rotate(-90)" text-anchor="middle">%s</text>' %
                   (TOP + ph / 2, escape(ylabel)))
    if title:
        svg.append('<text x="%d" y="24" font-size="15" font-weight="bold">%s</text>' % (LEFT, escape(title)))
    svg.append("</svg>")
    text = "\n".join(svg) + "\n"
    try:
        with open(out, "w") as f:
            f.write(text)
    except OSError as e:
        sys.exit("error: %s: write failed: %s" % (out, e.strerror))


if __name__ == "__main__":
    main(sys.argv[1:])
