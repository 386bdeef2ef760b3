#!/usr/bin/env python3
"""Reference optima of the bang-bang families at high precision (mpmath), for
OptimalBangBang.MatchesTheHighPrecisionReference in tests/test_optimal.cpp.

Independent of swimfit's code: the Lagrange point of docs/optimality.md ("The
bang-bang candidates") in the speeds u < w, by bisection on T(u) = tf with w
from the store, beside {1,0}; the farthest is printed for each structure.
The inputs are the doubles the test passes, exactly.
Run: python3 tests/data/bang_bang_reference.py
"""
from mpmath import mp, mpf, sqrt, log, atanh, tanh, acosh, exp, cosh


def exact(x):
    return mpf(float(x))


def optimum(a, b, E0, tf, k):
    """D* of the family with at most k full-thrust arcs; mpf inputs."""
    Ve = sqrt(b / a)
    rate = sqrt(a * b)

    def L(V):  # 2a/b times the store full thrust spends from rest to V
        return log(Ve**2 / (Ve**2 - V**2))

    def full_time(v, V):  # full thrust from v to V
        return (atanh(V / Ve) - atanh(v / Ve)) / rate

    Tc = acosh(exp(a * E0 / b)) / rate
    if tf <= Tc:
        return log(cosh(rate * tf)) / a  # {1}
    V1 = Ve * tanh(rate * Tc)
    best = E0 / b + log(1 + a * V1 * (tf - Tc)) / a  # {1,0}
    edge = Tc + 1 / (2 * a * V1)
    for j in range(2, k + 1):
        if tf <= edge:
            break

        def w_of(u):  # the store: j L(w) - (j - 1) L(u) = 2 a E0 / b
            y = (2 * a * E0 / b + (j - 1) * L(u)) / j
            return Ve * sqrt(1 - exp(-y))

        def T(u):
            w = w_of(u)
            return (full_time(0, w) + (j - 1) * (full_time(u, w) + (w - u) / (a * w * u)) +
                    w / (a * u * (w + u)))

        lo, hi = mpf(0), V1  # T falls from +inf to the edge
        for _ in range(4 * mp.prec):
            mid = (lo + hi) / 2
            if T(mid) > tf:
                lo = mid
            else:
                hi = mid
        u = (lo + hi) / 2
        w = w_of(u)
        Vf = w * u * (w + u) / (w * w + w * u + u * u)
        best = max(best, E0 / b + ((j - 1) * log(w / u) + log(w / Vf)) / a)
    return best


def band_edge(a, b, E0):
    rate = sqrt(a * b)
    Tc = acosh(exp(a * E0 / b)) / rate
    return Tc + 1 / (2 * a * sqrt(b / a) * tanh(rate * Tc))


CASES = [
    # the structure's full-thrust arcs k, a, b, E0, tf
    (2, "0.32", "1.802483", "176.3212", "48.3"),
    (3, "0.32", "1.802483", "176.3212", "48.3"),
    (3, "0.32", "1.802483", "176.3212", "105.35"),
    (4, "0.32", "1.5", "120", "150"),
    (2, "0.4", "2.2", "250", "600"),
    (3, "0.32", "1.8", "40", "2000"),
    (2, "0.32", "1.8", "3000", "800"),  # a*E0/b = 533: full thrust saturates at Ve
]

if __name__ == "__main__":
    print("// k, a, b, E0, tf, D*")
    for k, a, b, E0, tf in CASES:
        # Digits enough for 1 - V/Ve ~ exp(-2 a E0/b) where full thrust saturates.
        mp.dps = 50 + int(float(a) * float(E0) / float(b))
        D = optimum(exact(a), exact(b), exact(E0), exact(tf), k)
        print(f"{{{k}, {a}, {b}, {E0}, {tf}, {mp.nstr(D, 20)}}},")
    # Just above the band's edge, where the Lagrange point swims farther than
    # {1,0} by less than rounding but its derivatives differ: dD*/db, dD*/dE0
    # and dD*/dtf by central differences.
    print("// k, a, b, E0, tf, dD*/db, dD*/dE0, dD*/dtf")
    mp.dps = 60
    a, b, E0 = exact("0.32"), exact("1.802483"), exact("176.3212")
    tf_text = repr(float(band_edge(a, b, E0) + mpf("1e-7")))
    tf = exact(tf_text)
    h = mpf("1e-25")
    for k in (2, 3):
        derivs = [(optimum(a, b + h, E0, tf, k) - optimum(a, b - h, E0, tf, k)) / (2 * h),
                  (optimum(a, b, E0 + h, tf, k) - optimum(a, b, E0 - h, tf, k)) / (2 * h),
                  (optimum(a, b, E0, tf + h, k) - optimum(a, b, E0, tf - h, k)) / (2 * h)]
        print(f"{{{k}, 0.32, 1.802483, 176.3212, {tf_text}, " +
              ", ".join(mp.nstr(d, 17) for d in derivs) + "},")
