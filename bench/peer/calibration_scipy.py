#!/usr/bin/env python3
"""The {1,uc,0} calibration of Wang & Wang (2006) written with SciPy: the peer
that swimfit's BM_Calibration/0 is measured against (bench/peer/run).

The same two stages and the same closed forms as swimfit, written
independently from the paper:
  * stage 1: b such that full thrust from rest, D1(t) = ln cosh(sqrt(ab) t)/a,
    covers the shortest record in its time (brentq);
  * stage 2: E0 by least squares (least_squares, Levenberg-Marquardt with
    the exact derivative dD*/dE0 = 1/(3 a Vc^2), relative residuals) on the
    other records, each swum optimally in its time: full thrust to Vc, the
    cruise at Vc while the store lasts, then a glide of 1/(2 a Vc) (the
    Pontryagin condition, phi(t1) = 0 below, solved by brentq); full thrust
    throughout when tf <= Tc, and {1,0} when the condition has no root.

Prints the fitted b and E0 and the time of one whole calibration (the best of
several timeit repeats, in microseconds) as JSON.
"""
import argparse
import csv
import json
import math
import timeit

from scipy.optimize import brentq, least_squares


def race_time(text):
    """'1:45.35' or '48.30' in seconds."""
    if ":" in text:
        minutes, seconds = text.split(":")
        return 60.0 * float(minutes) + float(seconds)
    return float(text)


def read_records(path):
    rows = [line for line in open(path, encoding="utf-8") if not line.startswith("#")]
    return sorted(
        (float(r["distance_m"]), race_time(r["time"])) for r in csv.DictReader(rows)
    )


def log_cosh(x):
    # ln cosh x without overflow: x + ln(1 + e^-2x) - ln 2.
    return x + math.log1p(math.exp(-2.0 * x)) - math.log(2.0)


def full_thrust(a, b, t):
    """Distance and speed after full thrust from rest for t seconds."""
    k = math.sqrt(a * b)
    return log_cosh(k * t) / a, math.sqrt(b / a) * math.tanh(k * t)


def optimal_distance(a, b, E0, tf):
    """D*(tf) of the {1,uc,0} family and its exact derivative dD*/dE0."""
    k = math.sqrt(a * b)
    Tc = math.acosh(math.exp(a * E0 / b)) / k  # b * D1(Tc) = E0
    if tf <= Tc:  # {1}: the store outlasts the race
        return full_thrust(a, b, tf)[0], 0.0

    def cruise(t1):
        D1, Vc = full_thrust(a, b, t1)
        return D1, Vc, (E0 - b * D1) / (a * Vc**3)

    def phi(t1):
        _, Vc, tau = cruise(t1)
        return tf - t1 - tau - 1.0 / (2.0 * a * Vc)

    if not phi(Tc) > 0.0:  # {1,0}: full thrust until the store is empty, then glide
        D1, V1 = full_thrust(a, b, Tc)
        glide = tf - Tc
        D = D1 + math.log1p(a * V1 * glide) / a
        # Through Tc: dTc/dE0 = 1/(b V1), dV1/dTc = b - a V1^2.
        dV1 = b - a * V1 * V1
        dD_dTc = V1 + (dV1 * glide - V1) / (1.0 + a * V1 * glide)
        return D, dD_dTc / (b * V1)
    t1 = brentq(phi, 1e-12 * Tc, Tc, xtol=1e-15, rtol=8.9e-16)
    D1, Vc, tau = cruise(t1)
    glide = tf - t1 - tau
    # The envelope theorem: dD*/dE0 = 1/(3 a Vc^2) (the costate of the store).
    return D1 + Vc * tau + math.log1p(a * Vc * glide) / a, 1.0 / (3.0 * a * Vc * Vc)


def calibrate(records, a):
    (d1, t1), rest = records[0], records[1:]
    b = brentq(lambda b: full_thrust(a, b, t1)[0] - d1, 0.01, 100.0, xtol=1e-15, rtol=8.9e-16)

    def residuals(x):
        return [(optimal_distance(a, b, x[0], t)[0] - d) / d for d, t in rest]

    def jacobian(x):
        return [[optimal_distance(a, b, x[0], t)[1] / d] for d, t in rest]

    fit = least_squares(residuals, [100.0], jac=jacobian, method="lm",
                        xtol=1e-15, ftol=1e-15, gtol=1e-15)
    return b, fit.x[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--records", required=True)
    parser.add_argument("--a", type=float, default=0.32)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    records = read_records(args.records)
    b, E0 = calibrate(records, args.a)
    timer = timeit.Timer(lambda: calibrate(records, args.a))
    number, _ = timer.autorange()
    best = min(timer.repeat(repeat=args.repeats, number=number)) / number
    print(json.dumps({"b": b, "E0": E0, "microseconds": 1e6 * best}))


if __name__ == "__main__":
    main()
