"""Independent reference numbers for tests/component_damping.rs (scipy; run:
python3 tests/reference/component_damping_reference.py).

Two-part lumped chain along x (only ux free): point masses m = 1.0, 0.5, 0.8, 0.3 kg at points
0-3; springs ground-0 k1 = 1000, 0-1 k2 = 2000 (part "A"), 1-2 k3 = 1500, 2-3 k4 = 3000 N/m
(part "B"); the masses of points 0, 1 belong to "A", of points 2, 3 to "B".

Component modal damping, each body free at its interfaces and on its own supports:
- body A: DOFs 0, 1 with K_A (ground spring k1 and k2) and M_A = diag(1, 0.5); bands
  1 % below 8 Hz, 5 % above;
- body B: DOFs 1, 2, 3 with K_B (k3, k4) and M_B = diag(0, 0.8, 0.3): DOF 1 carries no mass of
  B and is condensed statically (Guyan), which leaves k4 between DOFs 2 and 3 (the free end of
  k3 carries no load): a rigid mode (undamped) and one elastic mode; constant ratio 3 %.
C_p = M_p Phi_p diag(2 zeta_i omega_i) Phi_p^T M_p, mass-normalised Phi_p (scipy.linalg.eigh).
System: M = diag(m), K of the four springs, C = C_A + C_B; the complex roots from the
first-order (companion) form by scipy.linalg.eig.
"""
import numpy as np
import scipy.linalg as sl

m = np.array([1.0, 0.5, 0.8, 0.3])
k1, k2, k3, k4 = 1000.0, 2000.0, 1500.0, 3000.0


def spring(n, i, j, k):
    a = np.zeros((n, n))
    a[i, i] += k
    if j is not None:
        a[j, j] += k
        a[i, j] -= k
        a[j, i] -= k
    return a


n = 4
K = spring(n, 0, None, k1) + spring(n, 0, 1, k2) + spring(n, 1, 2, k3) + spring(n, 2, 3, k4)
M = np.diag(m)
C = np.zeros((n, n))

# Body A on DOFs 0, 1.
KA = spring(2, 0, None, k1) + spring(2, 0, 1, k2)
MA = np.diag(m[:2])
wA2, PA = sl.eigh(KA, MA)
for w2, p in zip(wA2, PA.T):
    w = np.sqrt(w2)
    f = w / (2 * np.pi)
    z = 0.01 if f < 8.0 else 0.05
    b = np.zeros(n)
    b[:2] = MA @ p
    C += 2 * z * w * np.outer(b, b)
    print(f"body A mode: f = {f:.10f} Hz, zeta = {z}")

# Body B on DOFs 1, 2, 3 (local 0, 1, 2); local DOF 0 is massless: condense it.
KB = spring(3, 0, 1, k3) + spring(3, 1, 2, k4)
MB = np.diag([0.0, m[2], m[3]])
Kc = KB[1:, 1:] - np.outer(KB[1:, 0], KB[0, 1:]) / KB[0, 0]
Mc = MB[1:, 1:]
wB2, PB = sl.eigh(Kc, Mc)
for w2, p in zip(wB2, PB.T):
    if w2 < 1e-9 * wB2.max():
        print(f"body B rigid mode: omega^2 = {w2:.3e} (undamped)")
        continue
    w = np.sqrt(w2)
    b = np.zeros(n)
    b[2:] = Mc @ p
    C += 2 * 0.03 * w * np.outer(b, b)
    print(f"body B mode: f = {w / (2 * np.pi):.10f} Hz, zeta = 0.03")

A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
lam = sl.eigvals(A)
for r in sorted([r for r in lam if r.imag > 0], key=abs):
    print(f"system: lambda = {r.real:.12f} {r.imag:+.12f}i  zeta = {-r.real / abs(r):.12f}  |lambda|/2pi = {abs(r) / (2 * np.pi):.12f} Hz")

# Kinetic energy shares of the undamped system modes (for the shares test): T_p/T = sum over
# the part's masses of m_i phi_i^2 / phi^T M phi.
w2, P = sl.eigh(K, M)
for i, p in enumerate(P.T):
    ta = m[0] * p[0] ** 2 + m[1] * p[1] ** 2
    print(f"undamped mode {i + 1}: f = {np.sqrt(w2[i]) / (2 * np.pi):.10f} Hz, kinetic share A = {ta / (p @ M @ p):.12f}")
