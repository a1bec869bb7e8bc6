# The 2-D Keller-Skalak reference of cells::rotation::KellerSkalak2d (same formula) for ellipses
# of given reduced area nu = 4 pi A / P^2 (exact perimeter by the arithmetic-geometric mean):
# axis ratio b/a, deformation index D, lambda_c = 1 + 1/D, and at lambda = 1 and 3 the
# tank-treading inclination (degrees) and f_tt / shear (None: tumbles).
# Usage: python3 docs/keller_skalak_2d_table.py [NU ...]   (pure Python, no packages)
import math, sys

def perimeter(a, b):
    an, bn, total, power = a, b, (a * a + b * b) / 2, 0.5
    while abs(an - bn) > 1e-15 * an:
        cn = (an - bn) / 2
        an, bn = (an + bn) / 2, math.sqrt(an * bn)
        power *= 2
        total -= power * cn * cn
    return 2 * math.pi * total / an

def reduced_area(r):  # ellipse with semi-axes 1 and r
    return 4 * math.pi * math.pi * r / perimeter(1.0, r) ** 2

def axis_ratio(nu):
    lo, hi = 1e-9, 1.0
    for _ in range(200):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if reduced_area(mid) < nu else (lo, mid)
    return (lo + hi) / 2

def keller_skalak(d, lam):
    r = (1 - d) / (1 + d)
    g = (1 - r * r) / (1 + r * r)
    f = 1 + (lam - 1) * (1 + r * r) / (1 + r) ** 2
    b = (1 / g - g) / f + g
    q = 0.5 * (1 / r - r)
    if b >= 1:
        c = 1 / b
        return math.degrees(0.5 * math.acos(c)), 0.5 * c / (q * f) / (2 * math.pi)
    return None, math.sqrt(1 - b * b) / (2 * math.pi)

if __name__ == "__main__":
    nus = [float(v) for v in sys.argv[1:]] or [0.5, 0.6, 0.65, 0.7, 0.8, 0.85, 0.9, 0.95, 0.98]
    print("nu | b/a | D | lambda_c | lambda 1: inclination, f_tt/shear | lambda 3: inclination")
    for nu in nus:
        r = axis_ratio(nu)
        d = (1 - r) / (1 + r)
        i1, f1 = keller_skalak(d, 1.0)
        i3, _ = keller_skalak(d, 3.0)
        i3 = "tumbles" if i3 is None else f"{i3:.1f}"
        print(f"{nu} | {r:.3f} | {d:.3f} | {1 + 1 / d:.2f} | {i1:.1f}, {f1:.4f} | {i3}")
