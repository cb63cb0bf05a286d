"""Speed of the design studies (a script, not a test).

Usage: .venv/bin/python benchmarks/study.py [--chapter | --one]

Prints the cost of one study sample (layout changed, validated, built,
linearised, reduced and matched by eq. 17) for each variant, and the wall time
of the book's 1000-sample kinematic Monte Carlo of the double wishbone (+-1 mm
on every hardpoint coordinate), serially and on a 2-process pool, with its
ratio to 1000 single samples (the baseline: what the study adds to the
evaluations themselves). Goal (issue 13): under 20 s on 2 cores.

Before them, the compliance double wishbone from layout to Model I
equivalent parameters (built, settled, linearised, reduced to four states
and matched by eq. 17), side by side with the kinematic one (the baseline)
and as a ratio to it. Goal (issue 13): at most 30 ms. ``--one`` stops after
the single samples. With
``--chapter`` it also executes the chapter "Which hardpoint matters" and
prints its wall time. The machine's load average is printed first: a shared
machine slows everything alike.
"""

import argparse
import os
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from multibody import best_of  # benchmarks/multibody.py, beside this script

import qcar
from qcar import study


def to_equivalent(layout, variant):
    """Layout to Model I equivalent parameters (eq. 17), as study.evaluate does."""
    from qcar.equivalent import equivalent_parameters
    from qcar.reduce import REDUCTIONS

    full = qcar.QuarterCar(layout, variant).linearize()
    reduced = full if full.nstates == 4 else REDUCTIONS["Model I"](full, 4).sys
    return equivalent_parameters(reduced).parameters


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--chapter", action="store_true")
    parser.add_argument("--one", action="store_true", help="stop after the single samples")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    layout = qcar.load_layout("double_wishbone")
    changed = study.apply_changes(layout, {"hardpoints.strut_lower.y": 0.7001})
    to_equivalent(changed, "compliance")  # warm caches and imports
    kinematic = best_of(lambda: to_equivalent(changed, "kinematic"), 11)
    compliance = best_of(lambda: to_equivalent(changed, "compliance"), 11)
    print(f"layout -> Model I equivalent parameters, double wishbone: kinematic {1e3 * kinematic:.1f} ms, "
          f"compliance {1e3 * compliance:.1f} ms ({compliance / kinematic:.1f} x; goal <= 30 ms)")
    one = {}
    for variant in ("kinematic", "compliance"):
        study.evaluate(layout, variant)  # warm caches and imports
        one[variant] = best_of(lambda: study.evaluate(study.apply_changes(
            layout, {"hardpoints.strut_lower.y": 0.7001}), variant))
        print(f"one sample, {variant:<10} {1e3 * one[variant]:8.1f} ms")
    if args.one:
        return
    tolerances = {"hardpoints.*": 1e-3}
    start = time.perf_counter()
    serial = study.monte_carlo(layout, tolerances, 1000, 2000, predict=False)
    t_serial = time.perf_counter() - start
    with ProcessPoolExecutor(max_workers=2) as pool:
        start = time.perf_counter()
        parallel = study.monte_carlo(layout, tolerances, 1000, 2000, predict=False, executor=pool)
        t_pool = time.perf_counter() - start
    same = [dict(s.values) for s in serial.result.samples] == [dict(s.values) for s in parallel.result.samples]
    baseline = 1000 * one["kinematic"]
    print(f"1000-sample Monte Carlo, serial      {t_serial:6.2f} s  ({t_serial / baseline:.2f} x 1000 samples)")
    print(f"1000-sample Monte Carlo, 2 processes {t_pool:6.2f} s  ({t_pool / baseline:.2f} x 1000 samples; "
          f"goal < 20 s){'' if same else '  RESULTS DIFFER'}")
    if args.chapter:
        root = Path(__file__).resolve().parent.parent
        chapter = root / "book" / "05b-which-hardpoint-matters.ipynb"
        copy = Path("/tmp") / chapter.name
        copy.write_bytes(chapter.read_bytes())
        start = time.perf_counter()
        subprocess.run([sys.executable, str(root / "tools" / "execute_notebooks.py"), str(copy)], check=True,
                       capture_output=True, cwd=root / "book")
        print(f"chapter 'Which hardpoint matters'    {time.perf_counter() - start:6.2f} s")


if __name__ == "__main__":
    main()
