# Checks the 2-D exterior Stokes resistances used by cells::rotation::KellerSkalak2d
# (docs/validation.md, "The cell in shear flow"): a single-layer boundary-integral solution
# (Kress log quadrature) outside an ellipse with linear boundary velocity M x; prints the
# torque and off-axis strain moment per 2 pi eta for M = J (rotation) and M = K (strain), to be
# compared with [[a^2 + b^2, a^2 - b^2], [a^2 - b^2, (a + b)^2]].
# Usage: python3 docs/ellipse_resistance_bim.py A B [N]   (pure Python, no packages)
import math, sys

def solve(A, b):
    n = len(b); M = [row[:] + [b[i]] for i, row in enumerate(A)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(M[r][c])); M[c], M[p] = M[p], M[c]
        piv = M[c][c]
        for r in range(c + 1, n):
            fct = M[r][c] / piv
            if fct:
                Mr, Mc = M[r], M[c]
                for k in range(c, n + 1): Mr[k] -= fct * Mc[k]
    x = [0.0] * n
    for r in range(n - 1, -1, -1):
        x[r] = (M[r][n] - sum(M[r][k] * x[k] for k in range(r + 1, n))) / M[r][r]
    return x

def moments(a1, a2, Mgrad, N=96, eta=1.0):
    n = N // 2
    t = [2 * math.pi * k / N for k in range(N)]
    X = [(a1 * math.cos(s), a2 * math.sin(s)) for s in t]
    dX = [(-a1 * math.sin(s), a2 * math.cos(s)) for s in t]
    J = [math.hypot(*d) for d in dX]
    nrm = [(d[1] / j, -d[0] / j) for d, j in zip(dX, J)]
    w = 2 * math.pi / N
    def kress(d):  # weight for int ln(4 sin^2((t-s)/2)) phi(s) ds
        return -(2 * math.pi / n) * (sum(math.cos(m * d) / m for m in range(1, n)) + math.cos(n * d) / (2 * n))
    c = 1 / (4 * math.pi * eta)
    A = [[0.0] * (2 * N) for _ in range(2 * N)]
    for i in range(N):
        for j in range(N):
            d = t[i] - t[j]
            if i == j:
                rx, ry = dX[i][0] / J[i], dX[i][1] / J[i]
                smooth_log = math.log(J[i])
                rr = [[rx * rx, rx * ry], [rx * ry, ry * ry]]
            else:
                rx, ry = X[i][0] - X[j][0], X[i][1] - X[j][1]
                r2 = rx * rx + ry * ry
                smooth_log = 0.5 * math.log(r2) - 0.5 * math.log(4 * math.sin(d / 2) ** 2)
                rr = [[rx * rx / r2, rx * ry / r2], [rx * ry / r2, ry * ry / r2]]
            logw = -0.5 * kress(d) - w * smooth_log  # weight of -ln r
            for a in range(2):
                for b in range(2):
                    A[2 * i + a][2 * j + b] = c * J[j] * ((logw if a == b else 0.0) + w * rr[a][b])
    # remove the null vector f = n by adding n n^T
    for i in range(N):
        for j in range(N):
            for a in range(2):
                for b in range(2):
                    A[2 * i + a][2 * j + b] += nrm[i][a] * nrm[j][b] * w * J[j]
    rhs = []
    for x in X:
        rhs += [Mgrad[0][0] * x[0] + Mgrad[0][1] * x[1], Mgrad[1][0] * x[0] + Mgrad[1][1] * x[1]]
    f = solve(A, rhs)
    F = [[0.0, 0.0], [0.0, 0.0]]
    for k in range(N):
        for a in range(2):
            for b in range(2):
                F[a][b] += f[2 * k + a] * X[k][b] * w * J[k]
    return F

if __name__ == "__main__":
    a1, a2 = float(sys.argv[1]), float(sys.argv[2])
    N = int(sys.argv[3]) if len(sys.argv) > 3 else 96
    Jm = [[0, -1], [1, 0]]; Km = [[0, 1], [1, 0]]
    for name, Mg in (("J (rotation)", Jm), ("K (strain 12)", Km)):
        F = moments(a1, a2, Mg, N)
        torque = F[1][0] - F[0][1]; Q = F[0][1] + F[1][0]
        print(name, "torque/(2 pi)", torque / (2 * math.pi), "Q/(2 pi)", Q / (2 * math.pi))
    print("a1^2+a2^2", a1*a1+a2*a2, "a1^2-a2^2", a1*a1-a2*a2, "(a1+a2)^2", (a1+a2)**2)
