"""Benchmark: FASTSIM on a 40 x 40 grid, Numba kernel vs the plain NumPy implementation.

Prints the first call's time (JIT compile, or loading Numba's on-disk cache),
the compile time in a fresh process with an empty cache, and per creepage case
the median time per call of ``highfi.fastsim.fastsim`` (the public function,
validation and result object included), of the compiled kernel called from
Python (fields into preallocated arrays; Numba's dispatch of its twelve
arguments included), of the same kernel called from compiled code (a
compiled loop of calls, the way the curving solver's residual calls it: no
dispatch) and of the NumPy reference, measured in the same run, with the
ratio public/NumPy.  Targets: at least 30 times faster than NumPy; 15 us per
40 x 40 call.

Then the curving equilibrium's call, 20 x 20 cells from compiled code, with
the per-cell fields and with the totals alone (``store_fields=False``, what
the residual uses), and their ratio, measured in the same run.

Then the non-Hertzian patch (:mod:`highfi.nonhertz`) at the S1002/UIC60
gauge corner: its shape beside Hertz's and the time of the patch, of FASTSIM
on it, and of the whole point (patch and FASTSIM) against the Hertz point.

Last, Kalker's exact theory (:mod:`highfi.halfspace`) on CONTACT's combined
lateral-and-spin example: time per call and the errors of it and of FASTSIM
against CONTACT's exact-theory result, measured in the same run.

Run: ``python benchmarks/bench_fastsim.py [--repeats N] [--fine]``
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
from numba import njit

CASES = {
    "mostly stick (xi 1e-4)": (1e-4, 0.0, 0.0),
    "partial slip (xi 1e-3, eta 1e-3, phi 0.5 1/m)": (1e-3, 1e-3, 0.5),
    "full slip (xi 1e-2)": (1e-2, 0.0, 0.0),
    "flange spin (eta 5e-3, phi 2 1/m)": (0.0, 5e-3, 2.0),
}
PATCH = dict(a=6e-3, b=4e-3, N=1e5, mu=0.3)

_COLD_START = """
import time
t = time.perf_counter()
from highfi.fastsim import fastsim
fastsim(6e-3, 4e-3, 1e5, 0.3, 1e-3, 0.0, 0.0)
print(time.perf_counter() - t)
"""


def median_time(call, repeats: int, number: int) -> float:
    """Median over ``repeats`` of the mean time of ``number`` calls [s]."""
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(number):
            call()
        samples.append((time.perf_counter() - start) / number)
    return statistics.median(samples)


def compiled_loop():
    """A compiled loop of ``calls`` kernel calls (imported after the first-call timing).

    It returns the sum of Fx, which keeps every call.
    """
    from highfi.fastsim import _solve

    @njit
    def solve_repeatedly(calls, a, b, N, mu, xi, eta, phi, G, nu, bound, dx, fields):
        total = 0.0
        for _ in range(calls):
            total += _solve(a, b, N, mu, xi, eta, phi, G, nu, bound, dx, fields)[0]
        return total

    return solve_repeatedly


def cold_compile_seconds() -> float:
    """Import plus first call in a fresh interpreter with an empty Numba cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        out = subprocess.run([sys.executable, "-c", _COLD_START], env=env, check=True,
                             capture_output=True, text=True)
    return float(out.stdout.strip())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--fine", action="store_true",
                        help="also solve CONTACT's spin example with the exact solver on 40 x 40 "
                             "cells, CONTACT's own resolution (about a minute)")
    args = parser.parse_args()

    start = time.perf_counter()
    from highfi.fastsim import fastsim
    from highfi.fastsim_reference import fastsim_numpy
    fastsim(**PATCH, xi=1e-3, eta=0.0, phi=0.0)
    first = time.perf_counter() - start
    print(f"machine: {os.cpu_count()} cores; grid 40 x 40; patch a = 6 mm, b = 4 mm, "
          f"N = 100 kN, mu = 0.3")
    print(f"first call in this process (import + compile or cache load): {first * 1e3:.0f} ms")
    print(f"first call with an empty Numba cache (cold compile, fresh process): "
          f"{cold_compile_seconds():.2f} s")
    print()
    from highfi.constants import STEEL_POISSON_RATIO, STEEL_SHEAR_MODULUS_PA
    from highfi.fastsim import BOUND_CODES, _solve

    solve_repeatedly = compiled_loop()

    # The compiled call alone, into preallocated fields: what the curving
    # solver and the other kernels pay per patch.
    dx = np.empty(40)
    fields = np.empty((7, 40, 40))
    code = BOUND_CODES["parabolic"]
    header = (f"{'case':48s} {'numba us':>9s} {'kernel us':>9s} {'in loop':>9s} "
              f"{'numpy us':>9s} {'speedup':>8s}")
    print(header)
    print("-" * len(header))
    ratios = []
    for name, (xi, eta, phi) in CASES.items():
        creep = {"xi": xi, "eta": eta, "phi": phi}
        # Positional arguments, as the package's callers pass them (a keyword
        # dictionary unpacked per call would add its own cost to the timing).
        numba_s = median_time(lambda c=(xi, eta, phi): fastsim(PATCH["a"], PATCH["b"], PATCH["N"],
                                                               PATCH["mu"], *c),
                              args.repeats, 2000)
        kernel_s = median_time(
            lambda c=creep: _solve(PATCH["a"], PATCH["b"], PATCH["N"], PATCH["mu"], c["xi"],
                                   c["eta"], c["phi"], STEEL_SHEAR_MODULUS_PA,
                                   STEEL_POISSON_RATIO, code, dx, fields),
            args.repeats, 2000)
        loop_args = (PATCH["a"], PATCH["b"], PATCH["N"], PATCH["mu"], xi, eta, phi,
                     STEEL_SHEAR_MODULUS_PA, STEEL_POISSON_RATIO, code, dx, fields)
        solve_repeatedly(1, *loop_args)
        loop_s = median_time(lambda a=loop_args: solve_repeatedly(2000, *a),
                             args.repeats, 1) / 2000
        numpy_s = median_time(lambda c=creep: fastsim_numpy(**PATCH, **c), args.repeats, 50)
        ratios.append(numpy_s / numba_s)
        print(f"{name:48s} {numba_s * 1e6:9.1f} {kernel_s * 1e6:9.1f} {loop_s * 1e6:9.1f} "
              f"{numpy_s * 1e6:9.1f} {numpy_s / numba_s:7.1f}x")
    print()
    print(f"median speedup {statistics.median(ratios):.1f}x (target >= 30x); "
          f"smallest {min(ratios):.1f}x")
    print()
    equilibrium_grid(args.repeats)
    print()
    non_hertzian(args.repeats)
    print()
    exact_theory(args.repeats, args.fine)


def equilibrium_grid(repeats: int) -> None:
    """The curving residual's FASTSIM call (20 x 20, compiled loop): fields against totals."""
    from highfi.fastsim import BOUND_PARABOLIC, fastsim_kernel, flexibilities, kalker_coefficients

    a, b, N, mu = PATCH["a"], PATCH["b"], PATCH["N"], PATCH["mu"]

    @njit
    def march_repeatedly(calls, L1, L2, L3, cells, dx, store_fields):
        total = 0.0
        for _ in range(calls):
            total += fastsim_kernel(a, b, N, mu, 1e-3, 1e-3, 0.5, L1, L2, L3, BOUND_PARABOLIC,
                                    cells[0], cells[1], dx, cells[2], cells[3], cells[4],
                                    cells[5], cells[6], store_fields)[0]
        return total

    L1, L2, L3 = flexibilities(PATCH["a"], PATCH["b"], 82e9,
                               *kalker_coefficients(PATCH["a"] / PATCH["b"], 0.28))
    cells, dx = np.empty((7, 20, 20)), np.empty(20)
    times = {}
    for store_fields in (True, False):
        march_repeatedly(1, L1, L2, L3, cells, dx, store_fields)
        times[store_fields] = median_time(
            lambda f=store_fields: march_repeatedly(2000, L1, L2, L3, cells, dx, f),
            repeats, 1) / 2000
    print(f"curving equilibrium's call, 20 x 20, partial slip, compiled loop: with fields "
          f"{times[True] * 1e6:.1f} us, totals alone {times[False] * 1e6:.1f} us "
          f"(x{times[True] / times[False]:.1f})")


def non_hertzian(repeats: int) -> None:
    """Time the non-Hertzian patch and FASTSIM on it at the S1002/UIC60 gauge corner."""
    from highfi.contact import contact_patch
    from highfi.fastsim import fastsim_on_strips
    from highfi.geometry import SEPARATION_COLUMN, contact_geometry
    from highfi.hertz import relative_curvatures
    from highfi.nonhertz import SEPARATION_STEP_MM, nonhertzian_patch
    from highfi.profiles import standard

    geometry = contact_geometry(standard("S1002"), standard("UIC60"))
    point = geometry.interpolate(6.0)[0, 0]  # left wheel on the gauge corner, 0.44 rad
    A = float(relative_curvatures(point[2], point[3], point[6], point[7])[0])
    separation = point[SEPARATION_COLUMN:] * 1e-3
    N, case = 55e3, (-4e-3, -2e-3, -0.8)

    def patch():
        return nonhertzian_patch(separation, SEPARATION_STEP_MM * 1e-3, A, N)

    strips = patch()
    timings = {
        "non-Hertzian patch (40 strips)": median_time(patch, repeats, 200),
        "FASTSIM 40 x 40 on that patch": median_time(
            lambda: fastsim_on_strips(strips, 0.4, *case), repeats, 500),
        "Hertz + FASTSIM 40 x 40, same point": median_time(
            lambda: contact_patch(point, N, 0.4, *case, normal="hertz"), repeats, 500),
        "non-Hertzian + FASTSIM 40 x 40, same point": median_time(
            lambda: contact_patch(point, N, 0.4, *case, normal="non-hertzian"), repeats, 200),
    }
    hertz = contact_patch(point, N, 0.4, *case, normal="hertz")[1]
    other = contact_patch(point, N, 0.4, *case, normal="non-hertzian")[1]
    print(f"gauge corner (contact angle {point[2]:.2f} rad, N = {N / 1e3:.0f} kN): "
          f"Hertz {2 * hertz['a_mm']:.1f} x {hertz['patch_width_mm']:.2f} mm, "
          f"{hertz['p0_MPa']:.0f} MPa; non-Hertzian {2 * other['a_mm']:.1f} x "
          f"{other['patch_width_mm']:.2f} mm (equivalent ellipse), {other['p0_MPa']:.0f} MPa")
    for name, seconds in timings.items():
        print(f"{name:48s} {seconds * 1e6:9.1f} us")



def exact_theory(repeats: int, fine: bool) -> None:
    """Exact theory and FASTSIM against CONTACT's fastsim example, case 1 (exact theory)."""
    from highfi.fastsim import fastsim
    from highfi.halfspace import exact_rolling

    case = dict(a=8e-3, b=4e-3, N=82e3, mu=0.3, xi=0.0, eta=-6.25e-4, phi=0.625)
    exact_fy, exact_mz = -14.94e3, -48.21
    print("CONTACT's exact theory, a = 8 mm, b = 4 mm, N = 82 kN, eta = -6.25e-4, "
          f"phi = 0.625 1/m: Fy = {exact_fy / 1e3:.2f} kN, Mz = {exact_mz:.2f} N m")
    rows = [("FASTSIM 40 x 40, parabolic bound", lambda: fastsim(**case), 500),
            ("FASTSIM 40 x 40, elliptic bound", lambda: fastsim(**case, bound="elliptic"), 500),
            ("exact theory 20 x 20", lambda: exact_rolling(**case), 1)]
    if fine:
        rows.append(("exact theory 40 x 40", lambda: exact_rolling(**case, nx=40, ny=40), 1))
    start = time.perf_counter()
    exact_rolling(**case, nx=4, ny=4)
    print(f"exact solver, first call (compile or cache load): "
          f"{(time.perf_counter() - start) * 1e3:.0f} ms")
    for name, call, number in rows:
        result = call()
        seconds = median_time(call, max(1, repeats // 5) if number == 1 else repeats, number)
        print(f"{name:36s} {seconds * 1e3:10.3f} ms   Fy {100 * (result.Fy / exact_fy - 1):+6.1f} %"
              f"   Mz {100 * (result.Mz / exact_mz - 1):+6.1f} %")


if __name__ == "__main__":
    main()
