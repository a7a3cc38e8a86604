#!/usr/bin/env python3
"""Readable plots from penumbra-bench's CSV (docs/tradeoffs.md, "Pareto fronts").

    python3 docs/plot_tradeoffs.py [CSV ...] [--out DIR] [--machine TEXT]

CSV defaults to docs/tradeoffs-results.csv, DIR to docs/images. Needs python3-matplotlib (Debian's,
for Debian's /usr/bin/python3; scripts/install-deps.sh installs it) and nothing else outside the
standard library (Pillow, which matplotlib requires, stores the PNGs in 256 colours); it draws with
the Agg backend, so no display is needed.

Pareto rows: penumbra-bench's results.csv (columns scene, config, family, frame_ms, error; the
others are ignored). Per scene it writes DIR/pareto_<scene>.png: every configuration a point
(shape and colour by family), the Pareto front as a red staircase -- a configuration is on it when
no other is both at least as fast and at least as accurate and better in one of them, as
penumbra-bench's paretoFront() -- with its points labelled, the peers' defaults (family "peer") as
green stars, labelled, and Penumbra's defaults (pcf_2048) ringed. x is the frame's GPU time (light +
main passes) in ms, y the error as penumbra-bench defines it, both on log scales; an error of
exactly 0 is drawn on the bottom edge.

Scaling rows, from the same CSV or another one given after it:
    lights,frame_ms[,main_ms][,light_ms][,series]      -> DIR/scaling_lights.png
    triangles,frame_ms[,main_ms][,light_ms][,series]   -> DIR/scaling_triangles.png
A row counts as a lights (triangles) row when the file has a `lights` (`triangles`) column holding
a number and, if the file has a `family` column, that row's family is "lights" ("triangles"). One
line per `series` (else per `scene`, else one line), each ms column its own line style; x is log 2
(lights) or log 10 (triangles).

Exit status: 0 plots written; 1 failure; 2 bad arguments or input; 77 matplotlib not importable.
"""
import argparse
import csv
import math
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
PROG = "plot_tradeoffs"
FIG_W, FIG_H, DPI = 12.0, 7.5, 100  # every PNG is 1200x750 px (tests/CMakeLists.txt checks it)


class BadInput(Exception):
    pass


def load_matplotlib():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.lines import Line2D
        from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator
    except ImportError as e:
        sys.stderr.write(f"{PROG}: matplotlib is not importable by {sys.executable} ({e}); on Debian: "
                         "apt-get install python3-matplotlib (scripts/install-deps.sh), "
                         "then run it with /usr/bin/python3\n")
        sys.exit(77)
    return plt, Line2D, FixedLocator, FuncFormatter, NullLocator


# --- reading ----------------------------------------------------------------------------------

def number(text, where, column):
    try:
        v = float(text)
    except (TypeError, ValueError):
        raise BadInput(f"{where}: {column} '{text}' is not a number")
    if not math.isfinite(v):
        raise BadInput(f"{where}: {column} is {text}")
    return v


def read_csv(path):
    """-> (pareto rows, {'lights': rows, 'triangles': rows}) from one file."""
    try:
        f = open(path, newline="")
    except OSError as e:
        raise BadInput(f"{path}: {e.strerror}")
    with f:
        reader = csv.DictReader(f)
        cols = reader.fieldnames or []
        if not cols:
            raise BadInput(f"{path}: empty (no header line)")
        pareto, scaling = [], {"lights": [], "triangles": []}
        has_family = "family" in cols
        for line, row in enumerate(reader, start=2):
            where = f"{path}:{line}"
            if None in row or any(v is None for v in row.values()):
                raise BadInput(f"{where}: {len(cols)} columns in the header, not in this row")
            family = row.get("family", "")
            kind = None
            for k in ("lights", "triangles"):
                if k in cols and row[k].strip() != "" and (not has_family or family == k):
                    kind = k
                    break
            if kind:
                r = {"x": number(row[kind], where, kind), "frame_ms": number(row.get("frame_ms"), where, "frame_ms"),
                     "series": row.get("series") or row.get("scene") or ""}
                for c in ("main_ms", "light_ms"):
                    if c in cols and row[c].strip() != "":
                        r[c] = number(row[c], where, c)
                if r["x"] <= 0:
                    raise BadInput(f"{where}: {kind} {row[kind]} is not positive")
                scaling[kind].append(r)
                continue
            missing = [c for c in ("scene", "config", "frame_ms", "error") if c not in cols]
            if missing:
                if has_family and family in ("lights", "triangles"):
                    raise BadInput(f"{where}: a '{family}' row, but the file has no {family} column")
                raise BadInput(f"{path}: lacks the column(s) {', '.join(missing)} (a penumbra-bench results.csv, or "
                               "lights/triangles,frame_ms[,main_ms] for the scaling plots)")
            r = {"scene": row["scene"], "config": row["config"], "family": family,
                 "t": number(row["frame_ms"], where, "frame_ms"), "e": number(row["error"], where, "error")}
            for c in ("mismatch", "acne", "leak", "mae"):
                if c in cols and row[c].strip() != "":
                    r[c] = number(row[c], where, c)
            if r["t"] <= 0 or r["e"] < 0:
                raise BadInput(f"{where}: frame_ms {row['frame_ms']} / error {row['error']} out of range")
            pareto.append(r)
    return pareto, scaling


# --- the front --------------------------------------------------------------------------------

def pareto_front(rows):
    """Non-dominated rows (lower frame_ms and lower error), sorted by time: tools/bench/main.cpp's rule."""
    front = []
    for a in rows:
        dominated = any(b is not a and b["t"] <= a["t"] and b["e"] <= a["e"] and (b["t"] < a["t"] or b["e"] < a["e"])
                        for b in rows)
        if not dominated:
            front.append(a)
    return sorted(front, key=lambda r: (r["t"], r["e"]))


def error_definition(rows):
    """What `error` is in this scene, read off the columns: penumbra-bench writes mae for soft lights
    and mismatch + 10 (acne + leak) for hard ones."""
    def close(a, b):
        return abs(a - b) <= 1e-4 * max(abs(a), abs(b)) + 1e-9
    if all("mae" in r and close(r["e"], r["mae"]) for r in rows) and \
            not all(all(c in r for c in ("mismatch", "acne", "leak")) and
                    close(r["e"], r["mismatch"] + 10 * (r["acne"] + r["leak"])) for r in rows):
        return "error = mean |V \u2212 V$_{ref}$| over the judged pixels (soft light; V in 0\u20131)"
    if all(all(c in r for c in ("mismatch", "acne", "leak")) and
           close(r["e"], r["mismatch"] + 10 * (r["acne"] + r["leak"])) for r in rows):
        return "error = mismatch + 10 \u00d7 (acne + leak), fractions of the judged pixels"
    return "error (penumbra-bench's `error` column)"


# --- ticks ------------------------------------------------------------------------------------

def nice_log_ticks(lo, hi, max_ticks=10):
    """1-2-5 (or 1-only, or denser) values within [lo, hi] for a log axis."""
    for mant in ((1,), (1, 2, 5), (1, 1.5, 2, 3, 5, 7)):
        ticks = []
        for k in range(math.floor(math.log10(lo)) - 1, math.ceil(math.log10(hi)) + 1):
            for m in mant:
                v = m * 10.0 ** k
                if lo <= v * (1 + 1e-9) and v <= hi * (1 + 1e-9):
                    ticks.append(float(f"{v:.6g}"))
        if len(ticks) >= 4 and (len(ticks) <= max_ticks or mant == (1,)):
            return ticks
    # Under a decade and few of those: evenly spaced round values instead.
    raw = (hi - lo) / 5
    step = min((m * 10.0 ** math.floor(math.log10(raw)) for m in (1, 2, 2.5, 5, 10)), key=lambda s: abs(s - raw))
    first = math.ceil(lo / step) * step
    lin = [float(f"{first + i * step:.6g}") for i in range(int((hi - first) / step) + 1)]
    return lin if len(lin) > len(ticks) else ticks


def plain(v, _pos=None):
    if v == 0:
        return "0"
    if abs(v) >= 1e6 or abs(v) < 1e-4:
        k = math.floor(math.log10(abs(v)) + 1e-9)
        m = v / 10 ** k
        return f"10$^{{{k}}}$" if abs(m - 1) < 1e-6 else f"{m:g}\u00d710$^{{{k}}}$"
    return f"{v:.6g}"


# --- label placement --------------------------------------------------------------------------

def place_labels(fig, ax, labels, obstacles_px):
    """labels: (x_data, y_data, text, style, must) in priority order. Greedy: each label takes the
    first offset around its point whose box stays in the axes and overlaps no point and no earlier
    label; a label that must appear takes the least-bad offset, the others are dropped."""
    renderer = fig.canvas.get_renderer()
    axbox = ax.get_window_extent(renderer)
    px = DPI / 72.0
    boxes = [b for b in obstacles_px]

    def overlap(a, b):
        w = min(a[2], b[2]) - max(a[0], b[0])
        h = min(a[3], b[3]) - max(a[1], b[1])
        return w * h if w > 0 and h > 0 else 0.0

    offsets = []
    for r in (7, 13, 22, 34, 50):
        for ang in (30, -30, 150, -150, 0, 180, 75, -75, 105, -105):
            offsets.append((r * math.cos(math.radians(ang)), r * math.sin(math.radians(ang))))
    placed = 0
    for x, y, text, style, must in labels:
        X, Y = ax.transData.transform((x, y))
        probe = ax.text(0, 0, text, **style)
        bb = probe.get_window_extent(renderer)
        probe.remove()
        w, h = bb.width + 2, bb.height + 1
        best = None
        for dx, dy in offsets:
            ha = "left" if dx > 1 else "right" if dx < -1 else "center"
            va = "bottom" if dy > 1 else "top" if dy < -1 else "center"
            x0 = X + dx * px - (0 if ha == "left" else w if ha == "right" else w / 2)
            y0 = Y + dy * px - (0 if va == "bottom" else h if va == "top" else h / 2)
            box = (x0, y0, x0 + w, y0 + h)
            outside = box[0] < axbox.x0 + 2 or box[2] > axbox.x1 - 2 or box[1] < axbox.y0 + 2 or box[3] > axbox.y1 - 2
            cost = sum(overlap(box, b) for b in boxes) + (1e9 if outside else 0)
            if cost == 0:
                best = (0, dx, dy, ha, va, box)
                break
            if best is None or cost < best[0]:
                best = (cost, dx, dy, ha, va, box)
        if best[0] > 0 and not must:
            continue
        _, dx, dy, ha, va, box = best
        far = math.hypot(dx, dy) > 10
        ax.annotate(text, (x, y), xytext=(dx, dy), textcoords="offset points", ha=ha, va=va, zorder=6,
                    arrowprops=dict(arrowstyle="-", color="0.55", lw=0.6, shrinkA=0, shrinkB=4) if far else None,
                    **style)
        boxes.append(box)
        placed += 1
    return placed


# --- plots ------------------------------------------------------------------------------------

FAMILY_STYLE = {  # family -> (legend text, marker, colour)
    "resolution": ("resolution 256\u20134096 (2\u00d72 PCF)", "o", "#1f77b4"),
    "filter": ("filters (hard, box, Vogel disk, PCSS)", "s", "#ff7f0e"),
    "format": ("D16 maps", "^", "#9467bd"),
    "bias": ("normal offset 0 / 1.5", "D", "#8c564b"),
    "cascades": ("1, 2, 4 cascades", "p", "#17becf"),
    "planar": ("planar projection", "P", "#7f7f7f"),
    "moments": ("moment shadow maps, blur r 1\u20138", "X", "#e377c2"),
    "virtual": ("virtual shadow maps (sun), t 1, 2, 4", "h", "#bcbd22"),
}
PEER_STYLE = ("peers' defaults (Willems, Filament)", "*", "#2ca02c")
DEFAULTS = "pcf_2048"  # Penumbra's defaults: 2048^2 D32F, 2x2 PCF


def plot_scene(libs, scene, rows, out_path, machine):
    plt, Line2D, FixedLocator, FuncFormatter, NullLocator = libs
    front = pareto_front(rows)
    on_front = {id(r) for r in front}
    positive = [r["e"] for r in rows if r["e"] > 0]
    e_min = min(positive) if positive else 1e-4
    e_max = max(positive) if positive else 1e-3
    zero_y = e_min / 2.5  # where error 0 is drawn: the bottom edge
    has_zero = any(r["e"] == 0 for r in rows)
    y_lo = (zero_y / 1.15) if has_zero else e_min / 1.8
    y_hi = e_max * 1.8
    if y_hi / y_lo < 12:  # at least about a decade, centred
        mid = math.sqrt(y_lo * y_hi)
        y_lo, y_hi = mid / math.sqrt(12), mid * math.sqrt(12)
    ys = lambda r: r["e"] if r["e"] > 0 else zero_y  # noqa: E731
    t_min, t_max = min(r["t"] for r in rows), max(r["t"] for r in rows)
    x_lo, x_hi = t_min / 1.12, t_max * 1.12
    if x_hi / x_lo < 2.5:
        mid = math.sqrt(x_lo * x_hi)
        x_lo, x_hi = mid / math.sqrt(2.5), mid * math.sqrt(2.5)

    fig = plt.figure(figsize=(FIG_W, FIG_H), dpi=DPI)
    ax = fig.add_axes([0.085, 0.10, 0.62, 0.79])
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(y_lo, y_hi)
    for axis, lo, hi in ((ax.xaxis, x_lo, x_hi), (ax.yaxis, y_lo, y_hi)):
        axis.set_major_locator(FixedLocator(nice_log_ticks(lo, hi)))
        axis.set_major_formatter(FuncFormatter(plain))
        axis.set_minor_locator(NullLocator())
    if has_zero:  # the bottom edge reads 0
        ticks = [v for v in nice_log_ticks(y_lo, y_hi) if v > zero_y * 1.6] + [zero_y]
        ax.yaxis.set_major_locator(FixedLocator(ticks))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _p: "0" if abs(v / zero_y - 1) < 1e-6 else plain(v)))
    ax.grid(True, which="major", color="0.88", lw=0.8)
    ax.set_axisbelow(True)
    ax.set_xlabel("frame GPU time, light + main passes (ms, log scale)", fontsize=11)
    ax.set_ylabel(error_definition(rows) + " (log scale)", fontsize=10)
    title = f"{scene}: shadow error against frame time, {len(rows)} configurations"
    fig.suptitle(title, x=0.085, ha="left", y=0.975, fontsize=14, fontweight="bold")
    fig.text(0.085, 0.915, (machine + "; " if machine else "") + "lower left is better; red: the Pareto front "
             "(nothing else both faster and more accurate)", fontsize=9.5, color="0.3")

    # The front: a staircase (each front point holds its error until the next, faster-than-nothing
    # point is reached), then on to the right edge.
    fx = [r["t"] for r in front] + [x_hi]
    fy = [ys(r) for r in front] + [ys(front[-1])]
    ax.step(fx, fy, where="post", color="#d62728", lw=1.8, zorder=2)
    # Planar projection applies to receivers only; where it takes the front, the shadow maps' own
    # front (the same rule over the other rows) is drawn too, dashed.
    maps = [r for r in rows if r["family"] != "planar"]
    front2 = pareto_front(maps) if any(r["family"] == "planar" for r in front) and len(maps) > 1 else []
    fx2, fy2 = [], []
    if front2:
        fx2 = [r["t"] for r in front2] + [x_hi]
        fy2 = [ys(r) for r in front2] + [ys(front2[-1])]
        ax.step(fx2, fy2, where="post", color="#e8743b", lw=1.5, ls="--", zorder=2.5)
    front2 = [r for r in front2 if id(r) not in on_front]  # rung and labelled once
    on_front |= {id(r) for r in front2}

    handles, seen = [], set()
    for r in rows:
        fam = r["family"]
        label, marker, colour = PEER_STYLE if fam == "peer" else FAMILY_STYLE.get(fam, (fam or "other", "o", "0.4"))
        size = 15 if fam == "peer" else 7
        ax.plot([r["t"]], [ys(r)], ls="", marker=marker, ms=size, mfc=colour, mec="black" if fam == "peer" else "white",
                mew=0.8, zorder=4 if fam == "peer" else 3)
        if label not in seen:
            seen.add(label)
            handles.append((0 if fam == "peer" else 1, label,
                            Line2D([], [], ls="", marker=marker, ms=size * (0.8 if fam == "peer" else 1), mfc=colour,
                                   mec="black" if fam == "peer" else "white")))
    for r in front:
        ax.plot([r["t"]], [ys(r)], ls="", marker="o", ms=13, mfc="none", mec="#d62728", mew=1.6, zorder=5)
    for r in front2:
        ax.plot([r["t"]], [ys(r)], ls="", marker="o", ms=12, mfc="none", mec="#e8743b", mew=1.3, zorder=5)
    defaults = [r for r in rows if r["config"] == DEFAULTS]
    for r in defaults:
        ax.plot([r["t"]], [ys(r)], ls="", marker="s", ms=15, mfc="none", mec="black", mew=1.3, zorder=5)
    handles.sort(key=lambda h: h[0])
    leg = [h[2] for h in handles]
    names = [h[1] for h in handles]
    leg.append(Line2D([], [], color="#d62728", lw=1.8, marker="o", ms=11, mfc="none", mec="#d62728", mew=1.6))
    names.append("Pareto front (labelled)")
    if fx2:
        leg.append(Line2D([], [], color="#e8743b", lw=1.5, ls="--", marker="o", ms=10, mfc="none", mec="#e8743b",
                          mew=1.3))
        names.append("front of the shadow maps alone\n(without planar; labelled)")
    if defaults:
        leg.append(Line2D([], [], ls="", marker="s", ms=13, mfc="none", mec="black", mew=1.3))
        names.append(f"Penumbra's defaults ({DEFAULTS})")
    if has_zero:
        leg.append(Line2D([], [], ls="", marker="", ms=0))
        names.append("error 0: drawn on the bottom edge")
    fig.legend(leg, names, loc="upper left", bbox_to_anchor=(0.72, 0.89), fontsize=9.5, frameon=False,
               title="configurations", title_fontsize=10, alignment="left")
    fig.text(0.72, 0.10, "Unlabelled points: see the CSV\n(scene, config, frame_ms, error).\n"
             "Times are medians over the frames on one\nmachine; compare within one run.", fontsize=8.5,
             color="0.35", va="bottom")

    fig.canvas.draw()
    obstacles = []
    for r in rows:
        X, Y = ax.transData.transform((r["t"], ys(r)))
        s = 9 if r["family"] == "peer" or id(r) in on_front else 6
        obstacles.append((X - s, Y - s, X + s, Y + s))
    # The front's staircase as thin boxes, so labels sit beside it rather than on it.
    for xs_, ys_ in ((fx, fy), (fx2, fy2)):
        pts = [ax.transData.transform((x, y)) for x, y in zip(xs_, ys_)]
        for (x0, y0), (x1, _y1) in zip(pts, pts[1:]):
            obstacles.append((min(x0, x1), y0 - 1.5, max(x0, x1), y0 + 1.5))
        for i in range(1, len(pts)):
            x1 = pts[i][0]
            obstacles.append((x1 - 1.5, min(pts[i - 1][1], pts[i][1]), x1 + 1.5, max(pts[i - 1][1], pts[i][1])))

    def name(r):
        n = r["config"]
        if r["config"] == DEFAULTS:
            n += " (defaults)"
        if r["e"] == 0:
            n += " (error 0)"
        return n

    strong = dict(fontsize=8.5, color="#8b0000")
    peer = dict(fontsize=9, color="#1a6e1a", fontweight="bold")
    weak = dict(fontsize=7, color="0.45")
    labels = [(r["t"], ys(r), name(r), peer if r["family"] == "peer" else strong, True) for r in front + front2]
    labels += [(r["t"], ys(r), name(r), peer, True) for r in rows if r["family"] == "peer" and id(r) not in on_front]
    labels += [(r["t"], ys(r), name(r), strong if r["config"] == DEFAULTS else weak, r["config"] == DEFAULTS)
               for r in sorted(rows, key=lambda r: -r["e"]) if r["family"] != "peer" and id(r) not in on_front]
    place_labels(fig, ax, labels, obstacles)
    save(fig, plt, out_path)


def plot_scaling(libs, kind, rows, out_path, machine):
    plt, Line2D, FixedLocator, FuncFormatter, NullLocator = libs
    fig = plt.figure(figsize=(FIG_W, FIG_H), dpi=DPI)
    ax = fig.add_axes([0.085, 0.10, 0.62, 0.79])
    ax.set_xscale("log", base=2 if kind == "lights" else 10)
    xs = sorted({r["x"] for r in rows})
    x_lo, x_hi = xs[0] / 1.3, xs[-1] * 1.3
    if x_hi / x_lo < 4:
        x_lo, x_hi = x_lo / 2, x_hi * 2
    ax.set_xlim(x_lo, x_hi)
    if kind == "lights":
        powers = [2 ** k for k in range(0, 20) if x_lo <= 2 ** k <= x_hi]
        ax.xaxis.set_major_locator(FixedLocator(xs if len(xs) <= 12 else powers))
    else:
        ax.xaxis.set_major_locator(FixedLocator(nice_log_ticks(x_lo, x_hi)))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _p: f"{v:g}" if v < 1e3 else f"{v / 1e3:g}k" if v < 1e6
                                               else f"{v / 1e6:g}M"))
    ax.xaxis.set_minor_locator(NullLocator())
    ax.grid(True, which="major", color="0.88", lw=0.8)
    ax.set_axisbelow(True)
    what = {"lights": "shadowed lights in the scene (log\u2082 scale)",
            "triangles": "triangles in the scene (log scale)"}[kind]
    ax.set_xlabel(what, fontsize=11)
    ax.set_ylabel("GPU time per frame (ms)", fontsize=11)
    fig.suptitle(f"Frame time against {kind}", x=0.085, ha="left", y=0.975, fontsize=14, fontweight="bold")
    if machine:
        fig.text(0.085, 0.915, machine, fontsize=9.5, color="0.3")
    series = sorted({r["series"] for r in rows})
    colours = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#7f7f7f"]
    styles = {"frame_ms": ("frame (light + main)", "-", "o"), "main_ms": ("main pass", "--", "s"),
              "light_ms": ("light passes", ":", "^")}
    y_max = 0
    for i, s in enumerate(series):
        pts = sorted((r for r in rows if r["series"] == s), key=lambda r: r["x"])
        for col, (what, ls, marker) in styles.items():
            p = [(r["x"], r[col]) for r in pts if col in r]
            if not p:
                continue
            y_max = max(y_max, max(v for _, v in p))
            label = (f"{s}: " if s else "") + what
            ax.plot([a for a, _ in p], [b for _, b in p], ls=ls, marker=marker, color=colours[i % len(colours)], lw=1.6,
                    ms=6, label=label)
            if col == "frame_ms":
                for a, b in p:
                    ax.annotate(f"{b:.3g}", (a, b), xytext=(-5, 6), textcoords="offset points", ha="right",
                                fontsize=8, color=colours[i % len(colours)])
        one = [r for r in pts if r["x"] == 1]
        if kind == "lights" and one:
            ax.axhline(2 * one[0]["frame_ms"], color=colours[i % len(colours)], lw=0.8, ls="-.", alpha=0.6,
                       label=(f"{s}: " if s else "") + "2\u00d7 its 1-light frame (target, 32)")
            y_max = max(y_max, 2 * one[0]["frame_ms"])
    ax.set_ylim(0, y_max * 1.15 if y_max > 0 else 1)
    fig.legend(loc="upper left", bbox_to_anchor=(0.72, 0.89), fontsize=9.5, frameon=False)
    save(fig, plt, out_path)


def save(fig, plt, path):
    """Writes the PNG (atomically), as 256 colours where Pillow -- which matplotlib itself draws its
    PNGs with -- is there: a third of the size of the RGBA file, the same to the eye."""
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=DPI, metadata={"Software": None})
    plt.close(fig)
    try:
        from PIL import Image
        with Image.open(tmp) as im:
            small = im.convert("RGB").quantize(256, method=1)  # 1: maximum coverage, keeps small markers' colours
        small.save(tmp, optimize=True)
    except ImportError:
        pass
    os.replace(tmp, path)
    print(f"{PROG}: wrote {path}")


def main(argv):
    ap = argparse.ArgumentParser(prog="plot_tradeoffs.py", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="See the module docstring (or docs/tradeoffs.md) for the CSV columns.")
    ap.add_argument("csv", nargs="*", default=[os.path.join(HERE, "tradeoffs-results.csv")],
                    help="penumbra-bench results.csv, and/or scaling CSVs (default: docs/tradeoffs-results.csv)")
    ap.add_argument("--out", default=os.path.join(HERE, "images"), help="output directory (default: docs/images)")
    ap.add_argument("--machine", default="", help='machine the CSV was measured on, for the titles, e.g. '
                    '"lavapipe, Mesa 22.3.6, 2 cores"')
    a = ap.parse_args(argv)
    if not os.path.isdir(a.out):
        sys.stderr.write(f"{PROG}: --out {a.out}: not a directory\n")
        return 2
    pareto, scaling = [], {"lights": [], "triangles": []}
    try:
        for path in a.csv:
            p, s = read_csv(path)
            pareto += p
            for k in scaling:
                scaling[k] += s[k]
    except BadInput as e:
        sys.stderr.write(f"{PROG}: {e}\n")
        return 2
    if not pareto and not any(scaling.values()):
        sys.stderr.write(f"{PROG}: no rows to plot in {', '.join(a.csv)}\n")
        return 2
    libs = load_matplotlib()
    scenes = {}
    for r in pareto:
        scenes.setdefault(r["scene"], []).append(r)
    for scene, rows in scenes.items():
        safe = re.sub(r"[^A-Za-z0-9_.-]", "_", scene)
        plot_scene(libs, scene, rows, os.path.join(a.out, f"pareto_{safe}.png"), a.machine)
    for kind, rows in scaling.items():
        if rows:
            plot_scaling(libs, kind, rows, os.path.join(a.out, f"scaling_{kind}.png"), a.machine)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
