"""Speed of the DART quarter cars (a script, not a test).

Usage: .venv/bin/python benchmarks/multibody.py

For each shipped layout and variant it prints the time from layout file to
linear model, the cost of one dynamics evaluation (generalised forces plus
constrained accelerations), the wall time of a 3 s nonlinear road-step
simulation, and the linearisation cost in dynamics evaluations; 2n
evaluations (n = degrees of freedom) is the finite-difference floor.
Targets on 2 cores: linearisation under 20 ms (kinematic) and 60 ms
(compliance), a 3 s simulation under 2 s.
"""

import time

import numpy as np

import qcar


def best_of(function, repeat=5):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    qcar.QuarterCar("coaxial").linearize()  # import DART and warm caches once
    print(f"{'layout':<16} {'variant':<11} {'DOF':>4} {'layout->linear':>15} {'one dynamics':>13} "
          f"{'linearise':>10} {'lin/dyn':>8} {'3 s road step':>14}")
    for name in qcar.layout.shipped_layouts():
        for variant in qcar.multibody.VARIANTS:
            build = best_of(lambda: qcar.QuarterCar(name, variant).linearize(), repeat=3)
            car = qcar.QuarterCar(name, variant)
            car.linearize()
            q = car.equilibrium().q
            v = np.zeros(car.n)
            dynamics = best_of(lambda: car.accelerations(q, v, 10.0, 0.001), repeat=50)
            linearise = best_of(lambda: car._linear_matrices(), repeat=5)  # uncached
            if variant == "kinematic":
                t = np.linspace(0.0, 3.0, 301)
                simulation = f"{best_of(lambda: car.simulate(t, w=0.025), repeat=1):13.2f}s"
            else:
                simulation = "     (linear)"
            print(f"{name:<16} {variant:<11} {car.mobility:>4} {1e3 * build:>13.1f}ms {1e6 * dynamics:>11.0f}us "
                  f"{1e3 * linearise:>8.1f}ms {linearise / dynamics:>8.1f} {simulation:>14}")


if __name__ == "__main__":
    main()
