"""Benchmark: the fast ERB evaluator (Lakså App. A.4) next to direct quadrature and ``np.sin``.

Run:  PYTHONPATH=. python bench/bench_erb.py [--n 10000000] [--direct-n 20000] [--repeat 3]

All evaluators get the same seeded array of ``n`` uniform parameters in [0, 1] (values per second
= n / best wall time of ``repeat`` runs). The direct evaluator of the book (Alg. 12: Romberg
integration, Alg. 14, to 1e-15) is ~1000x slower, so it runs on the first ``direct-n`` parameters
and its rate is reported for that subset. Accuracy is measured in the same run against
``cadblend.bfunctions.erb()`` (which the tests check against mpmath to 4e-16).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import cadblend.bfunctions as bfn


def best_time(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--n", type=int, default=10_000_000, help="number of parameters (default 1e7)")
    ap.add_argument("--direct-n", type=int, default=20_000, help="subset for the Romberg evaluator")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    rng = np.random.default_rng(12345)
    t = rng.random(args.n)
    quintic = bfn.FastERB()  # m = 1024, quintic Hermite tables
    cubic = bfn.FastERB(scheme="cubic")  # the book's Algs. 15-17
    erb = bfn.erb()
    # build (and cache) the tables outside the timed region, as the book's initiate() does
    t_build = best_time(lambda: (bfn._erb._quintic_tables.cache_clear(), quintic(0.5)), 1)
    cubic(0.5)
    erb(0.5)

    n = args.n
    rows: list[tuple[str, float, int]] = []

    def run(label, fn, count=n):
        sec = best_time(fn, args.repeat)
        rows.append((label, count / sec, count))

    run("np.sin (reference speed)", lambda: np.sin(t))
    run("FastERB quintic  B", lambda: quintic(t))
    run("FastERB quintic  B, B', B''", lambda: quintic.eval(t, 2))
    run("FastERB cubic    B  (book Alg. 17)", lambda: cubic(t))
    run("FastERB cubic    B, B', B''", lambda: cubic.eval(t, 2))
    run("erb() BFunction  B  (adaptive quintic table)", lambda: erb(t))
    run("erb() BFunction  B, B', B'' (exact jets)", lambda: erb.eval(t, 2))
    sub = t[: args.direct_n]
    run("direct Alg. 12   B  (Romberg 1e-15)", lambda: bfn.erb_direct(sub, 0), count=sub.size)
    run("direct Alg. 12   B, B', B''", lambda: bfn.erb_direct(sub, 2), count=sub.size)

    sin_rate = rows[0][1]
    direct = {0: rows[-2][1], 2: rows[-1][1]}
    print(f"ERB type 1 (standard parameters), n = {n:,}; table build {t_build * 1e3:.1f} ms")
    print(
        f"{'evaluator':48s} {'values/s':>14s} {'time vs np.sin':>15s} {'speed-up vs direct':>19s}"
    )
    for label, rate, count in rows:
        ref = direct[2] if "B''" in label else direct[0]
        note = "" if count == n else f"  (on {count:,} parameters)"
        print(f"{label:48s} {rate:14.4g} {sin_rate / rate:14.2f}x {rate / ref:18.0f}x{note}")

    # accuracy in the same run (max abs error against erb(), which is mpmath-verified)
    grid = np.linspace(0.0, 1.0, 200_001)
    ref = erb.eval(grid, 2)
    print("\nmax |error| on a 200001-point grid   B          B'         B''")
    for label, fe in (("FastERB quintic m=1024", quintic), ("FastERB cubic m=1024 (book)", cubic)):
        e = np.abs(fe.eval(grid, 2) - ref).max(axis=1)
        print(f"{label:36s} {e[0]:9.2e}  {e[1]:9.2e}  {e[2]:9.2e}")
    print(f"{'Table A.2 (book, m=1024)':36s} {3.3e-13:9.2e}  {1.4e-9:9.2e}  {4.5e-6:9.2e}")


if __name__ == "__main__":
    main()
