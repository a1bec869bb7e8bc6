# Fixed-ellipse 2-D Keller-Skalak theory with a chosen shape of the membrane's tank-treading
# field, everything from a single-layer boundary-integral solution (Kress log quadrature).
#
# Cell: an ellipse (semi-axes a >= b, long axis at theta to the flow) with an inviscid membrane
# moving with a prescribed tangential field omega v(x); inside/outside viscosity ratio lambda;
# unbounded shear u = shear y. Conditions: zero torque, and zero net power on the membrane
# (what the outer fluid does on it is dissipated inside); with the single-layer density f of the
# exterior disturbance the power condition reads  int f.v ds + (lambda - 1) Phi_in[v] = 0,  the
# interior dissipation Phi_in from the interior traction of the single layer. Result:
# d theta/dt = -(shear/2)(1 - B cos 2 theta); tank-treading at cos 2 theta = 1/B when B >= 1.
#
# Two membrane fields, both one revolution per 2 pi / omega:
#   ks       Keller & Skalak's affine field omega (-a/b y, b/a x): material points uniform in the
#            ellipse parameter, crowded at the tips (spacing there b/a of the flanks'). This is
#            cells::rotation::KellerSkalak2d; the script reproduces its closed form (printed).
#   uniform  constant speed along the contour: a locally inextensible membrane, and the
#            bead-spring ring with equal springs (bond lengths measured equal within 5 % while
#            tank-treading, docs/validation.md).
# Usage: python3 docs/ellipse_membrane_field_bim.py [N] [D ...]   (pure Python, no packages;
# default N = 64, converged to 1e-9 against N = 128; D the deformation index (a-b)/(a+b))
#        python3 docs/ellipse_membrane_field_bim.py --shapes [--lambda R] OUT_DIR ...
#        python3 docs/ellipse_membrane_field_bim.py --bonds OUT_DIR ...
# The second form takes the membrane snapshots (membrane_strain_*.csv) of the second half of a
# `shear` run, fits each with a shape mirror-symmetric about both of its axes (polar radius
# r(phi) = sum over even k <= 20 of c_k cos(k phi) about the area centroid, long axis along the
# principal axis of the beads) and prints the uniform-field theory at lambda = R (default 1;
# inclination, f_tt / shear) and lambda_c for that fixed shape (N = 64; 0.01 degrees from
# N = 128). The third form prints how evenly the ring's bonds are spread along the contour.
import math, sys

def lu(A):
    n = len(A); A = [r[:] for r in A]; piv = list(range(n))
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(A[r][c])); A[c], A[p] = A[p], A[c]; piv[c], piv[p] = piv[p], piv[c]
        inv = 1.0 / A[c][c]; Ac = A[c]
        for r in range(c + 1, n):
            Ar = A[r]; fct = Ar[c] * inv
            if fct:
                Ar[c] = fct
                for k in range(c + 1, n): Ar[k] -= fct * Ac[k]
    return A, piv

def lusolve(LU, piv, b):
    n = len(LU); y = [b[p] for p in piv]
    for r in range(n):
        Lr = LU[r]; y[r] -= sum(Lr[k] * y[k] for k in range(r))
    for r in range(n - 1, -1, -1):
        Lr = LU[r]; y[r] = (y[r] - sum(Lr[k] * y[k] for k in range(r + 1, n))) / Lr[r]
    return y

class Ellipse:
    def __init__(self, a, b, N=128):
        self.a, self.b, self.N = a, b, N
        t = [2 * math.pi * k / N for k in range(N)]
        X = [(a * math.cos(s), b * math.sin(s)) for s in t]
        dX = [(-a * math.sin(s), b * math.cos(s)) for s in t]
        ddX = [(-a * math.cos(s), -b * math.sin(s)) for s in t]
        self._setup(t, X, dX, ddX)
    def _setup(self, t, X, dX, ddX):
        N = self.N; n = N // 2
        J = [math.hypot(*d) for d in dX]
        nrm = [(d[1] / j, -d[0] / j) for d, j in zip(dX, J)]
        tan = [(d[0] / j, d[1] / j) for d, j in zip(dX, J)]
        kap = [(d[0] * e[1] - d[1] * e[0]) / j ** 3 for d, e, j in zip(dX, ddX, J)]
        w = 2 * math.pi / N
        self.t, self.X, self.J, self.n, self.tan, self.kap, self.w = t, X, J, nrm, tan, kap, w
        def kress(d):
            return -(2 * math.pi / n) * (sum(math.cos(m * d) / m for m in range(1, n)) + math.cos(n * d) / (2 * n))
        c = 1 / (4 * math.pi)
        A = [[0.0] * (2 * N) for _ in range(2 * N)]
        K = [[0.0] * (2 * N) for _ in range(2 * N)]  # traction kernel: PV int T_ijk n_k(x) f_j ds
        for i in range(N):
            for j in range(N):
                d = t[i] - t[j]
                if i == j:
                    rx, ry = tan[i]; smooth_log = math.log(J[i])
                    rr = [[rx * rx, rx * ry], [rx * ry, ry * ry]]
                    # limit of -(1/pi) (r.n) r r / r^4 : r.n ~ -kap r^2/2 (r = x - y, y -> x)
                    kk = [[-(1 / math.pi) * (kap[i] / 2) * rr[p][q] for q in range(2)] for p in range(2)]
                else:
                    rx, ry = X[i][0] - X[j][0], X[i][1] - X[j][1]; r2 = rx * rx + ry * ry
                    smooth_log = 0.5 * math.log(r2) - 0.5 * math.log(4 * math.sin(d / 2) ** 2)
                    rr = [[rx * rx / r2, rx * ry / r2], [rx * ry / r2, ry * ry / r2]]
                    rn = rx * nrm[i][0] + ry * nrm[i][1]
                    kk = [[-(1 / math.pi) * rn / r2 * rr[p][q] for q in range(2)] for p in range(2)]
                logw = -0.5 * kress(d) - w * smooth_log
                for p in range(2):
                    for q in range(2):
                        A[2 * i + p][2 * j + q] = c * J[j] * ((logw if p == q else 0.0) + w * rr[p][q])
                        K[2 * i + p][2 * j + q] = kk[p][q] * w * J[j]
        for i in range(N):
            for j in range(N):
                for p in range(2):
                    for q in range(2):
                        A[2 * i + p][2 * j + q] += nrm[i][p] * nrm[j][q] * w * J[j]
        self.K = K
        self.LU, self.piv = lu(A)
    def density(self, u):
        return lusolve(self.LU, self.piv, u)
    def field(self, fn):
        out = []
        for k in range(self.N):
            out += list(fn(k))
        return out
    def dot(self, f, v):
        return sum((f[2 * k] * v[2 * k] + f[2 * k + 1] * v[2 * k + 1]) * self.J[k] * self.w for k in range(self.N))
    def torque(self, f):
        return sum((self.X[k][0] * f[2 * k + 1] - self.X[k][1] * f[2 * k]) * self.J[k] * self.w for k in range(self.N))
    def traction(self, f, side):
        Kf = [sum(self.K[r][c] * f[c] for c in range(2 * self.N)) for r in range(2 * self.N)]
        return [side * 0.5 * fi + kf for fi, kf in zip(f, Kf)]

def moments(e, vfield):
    """Torques T and membrane powers P of the unit fields: rotation J x, off-axis strain K x
    (K = [[0, 1], [1, 0]]) and the membrane field v; phi = interior dissipation of v."""
    X = e.X
    uJ = e.field(lambda k: (-X[k][1], X[k][0]))
    uK2 = e.field(lambda k: (X[k][1], X[k][0]))
    uV = e.field(vfield)
    fJ, fK2, fV = e.density(uJ), e.density(uK2), e.density(uV)
    return dict(TJ=e.torque(fJ), TK2=e.torque(fK2), TV=e.torque(fV), PJ=e.dot(fJ, uV),
                PV=e.dot(fV, uV), PK2=e.dot(fK2, uV), phi=e.dot(e.traction(fV, 1), uV))

def regime(m, lam):
    """(lambda, B, inclination in degrees or None, f_tt / shear or f_tumble / shear)."""
    Pl = m["PV"] + (lam - 1) * m["phi"]
    det = m["TJ"] * Pl - m["TV"] * m["PJ"]
    B = (m["TK2"] * Pl - m["TV"] * m["PK2"]) / det
    W = (m["TJ"] * m["PK2"] - m["PJ"] * m["TK2"]) / det  # omega = (shear / 2) cos 2 theta W
    if B >= 1:
        c = 1 / B
        return lam, B, math.degrees(0.5 * math.acos(c)), abs(0.5 * c * W) / (2 * math.pi)
    return lam, B, None, math.sqrt(1 - B * B) / (2 * math.pi)

def solve_theory(e, vfield, lams):
    m = moments(e, vfield)
    return [regime(m, lam) for lam in lams], m

def ks_field(e):
    return lambda k: (-e.a * math.sin(e.t[k]), e.b * math.cos(e.t[k]))

def uniform_field(e):
    # same revolution period 2 pi: constant speed P / (2 pi) along the contour
    P = sum(e.J) * e.w
    return lambda k: (e.tan[k][0] * P / (2 * math.pi), e.tan[k][1] * P / (2 * math.pi))

def critical(e, vfield):
    m = moments(e, vfield)
    lo, hi = 1.0, 50.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if regime(m, mid)[1] >= 1 else (lo, mid)
    return 0.5 * (lo + hi)

def load_ring(path):
    return [tuple(map(float, l.split(','))) for l in open(path).read().split('\n')[1:] if l.strip()]

def align_ring(p):
    n = len(p); A = cx = cy = 0.0
    for i in range(n):
        (x0, y0), (x1, y1) = p[i], p[(i + 1) % n]; c = x0 * y1 - x1 * y0
        A += c; cx += (x0 + x1) * c; cy += (y0 + y1) * c
    A /= 2; cx /= 6 * A; cy /= 6 * A
    q = [(x - cx, y - cy) for x, y in p]
    sxx = sum(x * x for x, y in q); syy = sum(y * y for x, y in q); sxy = sum(x * y for x, y in q)
    ang = 0.5 * math.atan2(2 * sxy, sxx - syy); c, s = math.cos(ang), math.sin(ang)
    return [(c * x + s * y, -s * x + c * y) for x, y in q]

def polar_fit(q, K=20, M=720):
    def ray(phi):
        dx, dy = math.cos(phi), math.sin(phi); best = None
        for i in range(len(q)):
            (x0, y0), (x1, y1) = q[i], q[(i + 1) % len(q)]; ex, ey = x1 - x0, y1 - y0
            den = dx * ey - dy * ex
            if abs(den) < 1e-14: continue
            t = (x0 * ey - y0 * ex) / den; u = (x0 * dy - y0 * dx) / den
            if t > 0 and -1e-12 <= u <= 1 + 1e-12: best = t if best is None else max(best, t)
        return best
    phis = [2 * math.pi * m / M for m in range(M)]; rs = [ray(f) for f in phis]
    return [(k, (1 if k == 0 else 2) / M * sum(r * math.cos(k * f) for r, f in zip(rs, phis)))
            for k in range(0, K + 1, 2)]

class PolarShape(Ellipse):
    def __init__(self, cs, N=64):
        self.N = N
        t = [2 * math.pi * k / N for k in range(N)]
        r = lambda f: sum(c * math.cos(k * f) for k, c in cs)
        r1 = lambda f: sum(-k * c * math.sin(k * f) for k, c in cs)
        r2 = lambda f: sum(-k * k * c * math.cos(k * f) for k, c in cs)
        X, dX, ddX = [], [], []
        for f in t:
            a0, a1, a2, co, si = r(f), r1(f), r2(f), math.cos(f), math.sin(f)
            X.append((a0 * co, a0 * si))
            dX.append((a1 * co - a0 * si, a1 * si + a0 * co))
            ddX.append((a2 * co - 2 * a1 * si - a0 * co, a2 * si + 2 * a1 * co - a0 * si))
        self._setup(t, X, dX, ddX)
    def reduced_area(self):
        P = sum(self.J) * self.w
        A = 0.5 * self.w * sum(self.J[k] * (self.X[k][0] * self.tan[k][1] - self.X[k][1] * self.tan[k][0])
                               for k in range(self.N))
        return 4 * math.pi * A / P ** 2

def shapes(d, lam=1.0):
    import glob
    strain = lambda f: float(f.rsplit('_', 1)[1][:-4])
    fs = sorted(glob.glob(d + '/membrane_strain_*.csv'), key=strain)
    out = []
    for f in fs:
        if strain(f) < strain(fs[-1]) / 2: continue
        s = PolarShape(polar_fit(align_ring(load_ring(f))))
        (u1,), _ = solve_theory(s, uniform_field(s), [lam])
        out.append((s.reduced_area(), u1[2], u1[3], critical(s, uniform_field(s))))
    tt = [o for o in out if o[1] is not None]
    nu, lc = (sum(o[i] for o in out) / len(out) for i in (0, 3))
    if len(tt) == len(out):
        state = (f"inclination {sum(o[1] for o in out) / len(out):.1f} ({' '.join(f'{o[1]:.1f}' for o in out)}),"
                 f" f_tt/shear {sum(o[2] for o in out) / len(out):.4f}")
    else:
        state = f"tumbles in {len(out) - len(tt)} of {len(out)} shapes"
    print(f"{d}: {len(out)} snapshots, fitted reduced area {nu:.3f}; uniform field at lambda {lam:g}: {state},"
          f" lambda_c {lc:.2f}")

def bonds(d):
    """Bond lengths of the second-half snapshots: mean near the tips (bond midpoint beyond 0.85
    of the farthest along the long axis) over mean at the flanks (within 0.3), and longest over
    shortest bond; the affine field would put the tip / flank ratio at b/a."""
    import glob
    strain = lambda f: float(f.rsplit('_', 1)[1][:-4])
    fs = sorted(glob.glob(d + '/membrane_strain_*.csv'), key=strain)
    ratios, spreads = [], []
    for f in fs:
        if strain(f) < strain(fs[-1]) / 2: continue
        q = align_ring(load_ring(f)); n = len(q)
        L = [math.dist(q[i], q[(i + 1) % n]) for i in range(n)]
        x = [abs(q[i][0] + q[(i + 1) % n][0]) / 2 for i in range(n)]
        tip = [l for l, v in zip(L, x) if v > 0.85 * max(x)]
        flank = [l for l, v in zip(L, x) if v < 0.3 * max(x)]
        ratios.append(sum(tip) / len(tip) / (sum(flank) / len(flank))); spreads.append(max(L) / min(L))
    print(f"{d}: {len(ratios)} snapshots, tip / flank bond length {min(ratios):.3f}-{max(ratios):.3f},"
          f" longest / shortest bond {sum(spreads) / len(spreads):.3f}")

def ks_closed(d, lam):
    r = (1 - d) / (1 + d); g = (1 - r * r) / (1 + r * r)
    F = 1 + (lam - 1) * (1 + r * r) / (1 + r) ** 2
    B = (1 / g - g) / F + g
    return math.degrees(0.5 * math.acos(1 / B)) if B >= 1 else None

if __name__ == "__main__":
    if sys.argv[1:2] == ["--shapes"]:
        rest, lam = sys.argv[2:], 1.0
        if rest[:1] == ["--lambda"]:
            lam, rest = float(rest[1]), rest[2:]
        for d in rest: shapes(d, lam)
        sys.exit()
    if sys.argv[1:2] == ["--bonds"]:
        for d in sys.argv[2:]: bonds(d)
        sys.exit()
    N = int(sys.argv[1]) if len(sys.argv) > 1 else 64
    ds = [float(v) for v in sys.argv[2:]] or [0.42, 0.45, 0.47, 0.50, 0.511]
    print("D | b/a | lambda_c: ks (BIM), 1 + 1/D, uniform | inclination at lambda 1: ks (BIM, closed), uniform"
          " | f_tt/shear at lambda 1: ks, uniform | inclination at lambda 3: ks, uniform")
    for d in ds:
        r = (1 - d) / (1 + d)
        e = Ellipse(1.0, r, N)
        lk, lu_ = critical(e, ks_field(e)), critical(e, uniform_field(e))
        (k1, k3), _ = solve_theory(e, ks_field(e), [1.0, 3.0])
        (u1, u3), _ = solve_theory(e, uniform_field(e), [1.0, 3.0])
        fmt = lambda x: "tumbles" if x is None else f"{x:.1f}"
        print(f"{d:.3f} | {r:.3f} | {lk:.3f}, {1 + 1 / d:.3f}, {lu_:.2f} | {fmt(k1[2])} ({fmt(ks_closed(d, 1.0))}), {fmt(u1[2])}"
              f" | {abs(k1[3]):.4f}, {abs(u1[3]):.4f} | {fmt(k3[2])}, {fmt(u3[2])}")
