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
        n = N // 2
        t = [2 * math.pi * k / N for k in range(N)]
        X = [(a * math.cos(s), b * math.sin(s)) for s in t]
        dX = [(-a * math.sin(s), b * math.cos(s)) for s in t]
        ddX = [(-a * math.cos(s), -b * math.sin(s)) for s in t]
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

def solve_theory(e, vfield, lams):
    X = e.X
    uJ = e.field(lambda k: (-X[k][1], X[k][0]))
    uK2 = e.field(lambda k: (X[k][1], X[k][0]))
    uV = e.field(vfield)
    fJ, fK2, fV = e.density(uJ), e.density(uK2), e.density(uV)
    TJ, TK2, TV = e.torque(fJ), e.torque(fK2), e.torque(fV)
    PJ, PV, PK2 = e.dot(fJ, uV), e.dot(fV, uV), e.dot(fK2, uV)
    phi = e.dot(e.traction(fV, 1), uV)
    out = []
    for lam in lams:
        Pl = PV + (lam - 1) * phi
        det = TJ * Pl - TV * PJ
        B = (TK2 * Pl - TV * PK2) / det
        W = (TJ * PK2 - PJ * TK2) / det   # omega = (gamma/2) cos2theta W
        if B >= 1:
            c = 1 / B; out.append((lam, B, math.degrees(0.5 * math.acos(c)), 0.5 * c * W / (2 * math.pi)))
        else:
            out.append((lam, B, None, math.sqrt(1 - B * B) / (2 * math.pi)))
    return out, dict(TJ=TJ, TK2=TK2, TV=TV, PJ=PJ, PV=PV, PK2=PK2, phi=phi)

def ks_closed(a, b, lam):
    r = b / a; g = (1 - r * r) / (1 + r * r); F = 1 + (lam - 1) * (1 + r * r) / (1 + r) ** 2
    B = (1 / g - g) / F + g; q = 0.5 * (1 / r - r)
    if B >= 1:
        c = 1 / B; return B, math.degrees(0.5 * math.acos(c)), 0.5 * c / (q * F) / (2 * math.pi)
    return B, None, math.sqrt(1 - B * B) / (2 * math.pi)

def ks_field(e):
    return lambda k: (-e.a * math.sin(e.t[k]), e.b * math.cos(e.t[k]))

def uniform_field(e):
    # same revolution period 2 pi: constant speed P / (2 pi) along the contour
    P = sum(e.J) * e.w
    return lambda k: (e.tan[k][0] * P / (2 * math.pi), e.tan[k][1] * P / (2 * math.pi))

def critical(e, vfield):
    lo, hi = 1.0, 50.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        (r,), _ = solve_theory(e, vfield, [mid])
        lo, hi = (mid, hi) if r[1] >= 1 else (lo, mid)
    return 0.5 * (lo + hi)

def ks_closed(d, lam):
    r = (1 - d) / (1 + d); g = (1 - r * r) / (1 + r * r)
    F = 1 + (lam - 1) * (1 + r * r) / (1 + r) ** 2
    B = (1 / g - g) / F + g
    return math.degrees(0.5 * math.acos(1 / B)) if B >= 1 else None

if __name__ == "__main__":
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
