#!/usr/bin/env python3
"""Reference first hits against a box under a bend whose region turns 4.4 rad (more than pi),
computed piece by piece, independently of nlcsg's method: the bent region and the two rigid
legs beyond it, each an exact inside test of its own (no inverse with a branch cut), the
object their union; first hits by dense sampling and bisection, normals by the cofactor of
the forward map's Jacobian (DESIGN.md section 5). Writes far-bend-hits.csv beside itself.

    python3 tests/reference/far_bend_hits.py
"""
import math
import os
import random

K, Y0, REGION = 2.0, 0.2, (-1.0, 1.2)
BOX = ((-0.15, -1.5, -0.15), (0.15, 1.5, 0.15))
LO, HI = K * (REGION[0] - Y0), K * (REGION[1] - Y0)
SAMPLES = 40000


def in_box(p, grow=0.0):
    return all(BOX[0][i] - grow <= p[i] <= BOX[1][i] + grow for i in range(3))


def sector_point(P):
    """The child point of parent point P in the bent region, if P is in its wedge."""
    x, y, z = P
    a, b = y - Y0, 1.0 / K - z
    rho = math.hypot(a, b)
    if rho == 0.0:
        return None
    theta = math.atan2(a, b)
    for m in (-1, 0, 1):
        t = theta + 2 * math.pi * m
        if LO <= t <= HI:
            return (x, Y0 + t / K, 1.0 / K - rho)
    return None


def leg_point(P, theta, end):
    """The child point of P under the rigid motion of the leg at angle theta (end: y there)."""
    x, y, z = P
    s, c = math.sin(theta), math.cos(theta)
    u = -s * (y - Y0) + c * (z - 1.0 / K)
    w = c * (y - Y0) + s * (z - 1.0 / K)
    return (x, end + w, u + 1.0 / K)


def pieces(P):
    """(piece, child point) for every piece whose part of the object holds P."""
    out = []
    q = sector_point(P)
    if q is not None and REGION[0] <= q[1] <= REGION[1]:
        out.append(("sector", q))
    q = leg_point(P, LO, REGION[0])
    if q[1] < REGION[0]:
        out.append(("low", q))
    q = leg_point(P, HI, REGION[1])
    if q[1] > REGION[1]:
        out.append(("high", q))
    return out


def inside(P, grow=0.0):
    return any(in_box(q, grow) for _, q in pieces(P))


def forward(p):
    """Barr's bend of child point p (DESIGN.md section 5)."""
    x, y, z = p
    yh = min(max(y, REGION[0]), REGION[1])
    theta = K * (yh - Y0)
    s, c = math.sin(theta), math.cos(theta)
    return (x, -s * (z - 1.0 / K) + Y0 + c * (y - yh), c * (z - 1.0 / K) + 1.0 / K + s * (y - yh))


def at(o, d, t):
    return tuple(o[i] + t * d[i] for i in range(3))


def jacobian(piece, q):
    """The forward map's Jacobian at child point q of piece."""
    if piece == "sector":
        theta = K * (q[1] - Y0)
        kh = K
    else:
        theta = LO if piece == "low" else HI
        kh = 0.0
    s, c = math.sin(theta), math.cos(theta)
    z = q[2]
    return [[1, 0, 0], [0, c * (1 - kh * z), -s], [0, s * (1 - kh * z), c]]


def cofactor_times(J, n):
    def m(r, c):
        return J[r][c]

    cof = [[0.0] * 3 for _ in range(3)]
    for r in range(3):
        for c in range(3):
            rs = [i for i in range(3) if i != r]
            cs = [i for i in range(3) if i != c]
            minor = m(rs[0], cs[0]) * m(rs[1], cs[1]) - m(rs[0], cs[1]) * m(rs[1], cs[0])
            cof[r][c] = (-1) ** (r + c) * minor
    v = [sum(cof[r][c] * n[c] for c in range(3)) for r in range(3)]
    length = math.sqrt(sum(x * x for x in v))
    return [x / length for x in v]


def first_hit(o, d, t_far):
    step = t_far / SAMPLES
    prev = 0.0
    if inside(at(o, d, 0.0)):
        return None
    for i in range(1, SAMPLES + 1):
        t = i * step
        if inside(at(o, d, t)):
            lo, hi = prev, t
            while hi - lo > 1e-15 * max(1.0, hi):
                mid = 0.5 * (lo + hi)
                if inside(at(o, d, mid)):
                    hi = mid
                else:
                    lo = mid
                if mid in (lo, hi) and hi - lo < 1e-14:
                    break
            return hi
        prev = t
    return False


def normal_at(o, d, t):
    """The outward normal where the ray enters at t: of the piece it enters, by the face of the
    box nearest its child point."""
    P = at(o, d, t + 1e-9)
    best = None
    for piece, q in pieces(P):
        if not in_box(q, 1e-7):
            continue
        for i in range(3):
            for side, bound in ((-1, BOX[0][i]), (1, BOX[1][i])):
                gap = abs(q[i] - bound)
                if best is None or gap < best[0]:
                    n = [0.0, 0.0, 0.0]
                    n[i] = float(side)
                    best = (gap, piece, q, n)
    _, piece, q, n = best
    return cofactor_times(jacobian(piece, q), n)


def row(name, o, d):
    length = math.sqrt(sum(x * x for x in d))
    d = tuple(x / length for x in d)
    t = first_hit(o, d, 12.0)
    if t is None:
        return None
    fields = [name] + [repr(x) for x in o] + [repr(x) for x in d]
    if t is False:
        # A miss is kept only if the ray stays 0.01 away.
        step = 12.0 / SAMPLES
        if any(inside(at(o, d, i * step), 0.01) for i in range(SAMPLES + 1)):
            return None
        return ",".join(fields + ["0", "", "", "", "", ""])
    # A hit is kept only if the ray enters for more than 0.01.
    if not all(inside(at(o, d, t + f * 0.01)) for f in (0.01, 0.25, 0.5, 0.75, 1.0)):
        return None
    n = normal_at(o, d, t)
    cos = -sum(n[i] * d[i] for i in range(3))
    if cos < 0.05:
        return None
    return ",".join(fields + ["1", repr(t)] + [repr(x) for x in n] + [repr(cos)])


def main():
    rows = []
    # The ray of issue 28: both strategies once took the exit face at t = 3.016533 for its
    # first hit; it enters through the end cap of the low leg at t = 2.2858971.
    issue = row(
        "far_bend",
        (-0.88979475679426201, 2.3720771273854426, 1.7994899543315852),
        (0.32561270530621084, -0.89497521624999266, -0.30495201006297584),
    )
    rows.append(issue)
    for seed in (1, 2):
        rng = random.Random(seed)
        kept = 0
        while kept < 60:
            u = [rng.gauss(0, 1) for _ in range(3)]
            r = math.sqrt(sum(x * x for x in u))
            o = tuple(0.2 + 3.5 * x / r for x in u)
            # Aimed at a point of the object (or near it), so that most rays hit.
            target = forward(tuple(rng.uniform(BOX[0][i] - 0.1, BOX[1][i] + 0.1) for i in range(3)))
            r = row("far_bend", o, tuple(target[i] - o[i] for i in range(3)))
            if r is not None:
                rows.append(r)
                kept += 1
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "far-bend-hits.csv"), "w") as f:
        f.write(
            "# Reference first hits against box (-0.15,-1.5,-0.15)-(0.15,1.5,0.15) under\n"
            "# bend(y, rate 2, centre 0.2, region [-1, 1.2]): its region turns 4.4 rad, so the\n"
            "# legs overlap in the parent. Piece by piece (the bent region and the two rigid legs,\n"
            "# each its own exact inside test), dense sampling (40000 samples over t in [0, 12]) +\n"
            "# bisection, float64; by tests/reference/far_bend_hits.py (seeds 1 and 2, and the ray\n"
            "# of issue 28 first). Labels as in nonlinear-hits.csv. Ray: o + t d, |d| = 1.\n"
            "case,ox,oy,oz,dx,dy,dz,hit,t,nx,ny,nz,cos_incidence\n"
        )
        for r in rows:
            f.write(r + "\n")
    print(f"{len(rows)} rows; the issue's ray: {issue}")


main()
