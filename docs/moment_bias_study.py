#!/usr/bin/python3
"""Why moment shadow maps centre their depths (docs/shadow-maps.md, "Moment shadow maps").

Runs the Hamburger four-moment reconstruction of shaders/include/penumbra_moments.glsl in 32-bit
floats (numpy float32, every operation rounded as the GPU rounds it) for moments of z itself (0..1,
biased toward the uniform distribution's (1/2, 1/3, 1/4, 1/5)) and of u = 2z - 1 (biased toward
(0, 1/3, 0, 1/5)), at several moment biases, and prints per case:
  - the worst error of the occluded fraction over two-depth distributions (occluder at z1 over a
    fraction p of the filter, the receiver's own surface at z1 + gap the rest; the receiver 1e-4 in
    front of its surface), and how many of them came out NaN;
  - the light a receiver keeps 0.001, 0.0035 and 0.01 of the depth range behind a single occluder
    at 0.1, 0.5 and 0.9 (the contact leak).
Usage: python3 docs/moment_bias_study.py   (needs python3-numpy, which python3-matplotlib brings)
"""
import sys

try:
    import numpy as np
except ImportError:
    print("moment_bias_study: numpy is not importable (apt-get install python3-numpy)", file=sys.stderr)
    sys.exit(77)

F = np.float32


def visibility(b, zf, bias, centred):
    b = np.array(b, dtype=F)
    zf = F(zf)
    target = np.array([0, 1 / 3, 0, 0.2] if centred else [0.5, 1 / 3, 0.25, 0.2], dtype=F)
    b = (F(1) - F(bias)) * b + F(bias) * target
    d2 = max(b[1] - b[0] * b[0], F(1e-10))
    l32 = (b[2] - b[0] * b[1]) / d2
    d3 = max((b[3] - b[1] * b[1]) - l32 * l32 * d2, F(1e-12))
    y2 = zf - b[0]
    y3 = zf * zf - b[1] - l32 * y2
    c2 = y3 / d3
    c1 = y2 / d2 - l32 * c2
    c0 = F(1) - b[0] * c1 - b[1] * c2
    p, q = c1 / c2, c0 / c2
    r = np.sqrt(max(F(0.25) * p * p - q, F(0)))
    z2, z3 = -F(0.5) * p - r, -F(0.5) * p + r
    occluded = F(0)
    if zf > z3:
        occluded = F(1) - (b[1] - b[0] * (z2 + z3) + z2 * z3) / ((zf - z2) * (zf - z3))
    elif zf > z2:
        occluded = (b[1] - b[0] * (zf + z3) + zf * z3) / ((z2 - zf) * (z2 - z3))
    return F(1) - min(max(occluded, F(0)), F(1))


def moments(depths, weights, centred):
    z = np.array(depths, dtype=np.float64)
    w = np.array(weights, dtype=np.float64) / np.sum(weights)
    if centred:
        z = 2 * z - 1
    return [F(np.sum(w * z ** k)) for k in (1, 2, 3, 4)]


def depth(z, centred):
    return 2 * z - 1 if centred else z


def main():
    np.seterr(all="ignore")
    print("depths    bias     worst two-depth error (NaN)   light kept behind one occluder at 0.1 / 0.5 / 0.9,"
          " 0.001 / 0.0035 / 0.01 behind")
    for centred in (False, True):
        for bias in (3e-7, 1e-6, 3e-6, 1e-5, 3e-5):
            worst, nans = 0.0, 0
            for z1 in (0.05, 0.3, 0.6, 0.9):
                for gap in (0.01, 0.05, 0.2):
                    for p in (0, 0.1, 0.25, 0.5, 0.75, 0.9, 1):
                        z2 = min(z1 + gap, 1.0)
                        v = visibility(moments([z1, z2], [p, 1 - p], centred), depth(z2 - 1e-4, centred), bias, centred)
                        if not np.isfinite(v):
                            nans += 1
                            continue
                        worst = max(worst, abs(float(v) - (1 - p)))
            kept = []
            for z in (0.1, 0.5, 0.9):
                kept.append(" ".join("%.3f" % visibility(moments([z], [1], centred), depth(z + d, centred), bias, centred)
                                     for d in (0.001, 0.0035, 0.01)))
            print("%-9s %-8g %8.4f (%d)                     %s" % ("u = 2z-1" if centred else "z", bias, worst, nans,
                                                                   "  |  ".join(kept)))


if __name__ == "__main__":
    main()
