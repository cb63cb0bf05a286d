"""The ``qcar`` command: check, report on and sweep suspension layouts.

Examples
--------
::

    qcar check my_layout.toml
    qcar report double_wishbone --variant compliance --json
    qcar sweep double_wishbone --param hardpoints.strut_lower.y --values 0.66:0.74:9

Exit codes: 0 success, 1 a layout that fails validation, 2 a bad command
line (argparse's convention).
"""

from __future__ import annotations

import argparse
import json
import sys

__all__ = ["main"]

_REDUCTIONS = {"modal": "Model I", "balanced": "Model II", "perturbation": "Model III"}


def _load(path):
    from qcar.layout import load_layout

    return load_layout(path)


def _report(layout, variant: str, reduction: str) -> dict:
    from qcar.equivalent import equivalent_parameters
    from qcar.kinematics import motion_ratio
    from qcar.multibody import QuarterCar
    from qcar.reduce import REDUCTIONS
    from qcar.report import oscillatory_modes

    car = QuarterCar(layout, variant)
    sys_full = car.linearize()
    reduced = sys_full if sys_full.nstates == 4 else REDUCTIONS[_REDUCTIONS[reduction]](sys_full, 4).sys
    params = equivalent_parameters(reduced).parameters.as_dict()
    kinematic = car if variant == "kinematic" else QuarterCar(layout, "kinematic")
    return {
        "layout": layout.path, "name": layout.name, "variant": variant,
        "states": car.state_count, "degrees_of_freedom": car.mobility,
        "reduction": None if sys_full.nstates == 4 else _REDUCTIONS[reduction],
        "modes": [{"frequency_hz": m["fn"], "damping_ratio": m["zeta"]} for m in oscillatory_modes(sys_full)],
        "motion_ratio": motion_ratio(kinematic),
        "equivalent_parameters": params,
        "component_data": dict(layout.component_data),
    }


def _print_report(r: dict) -> None:
    from qcar.twomass import PARAMETER_UNITS

    print(f"{r['name']}\n  file: {r['layout']}\n  variant: {r['variant']}, {r['degrees_of_freedom']} DOF, "
          f"{r['states']} states" + (f", reduced to 4 by {r['reduction']}" if r["reduction"] else ""))
    for i, m in enumerate(r["modes"], 1):
        print(f"  mode {i}: {m['frequency_hz']:.3f} Hz, damping ratio {m['damping_ratio']:.3f}")
    print(f"  motion ratio: {r['motion_ratio']:.4f}")
    print(f"  {'parameter':<12}{'equivalent':>14}{'component':>14}{'ratio':>9}")
    for k, v in r["equivalent_parameters"].items():
        c = r["component_data"][k]
        print(f"  {k + ' (' + PARAMETER_UNITS[k] + ')':<12}{v:>14.6g}{c:>14.6g}{v / c:>9.4f}")


def _figures(layout, variant: str, folder: str) -> list[str]:
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    from qcar import plots
    from qcar.multibody import QuarterCar

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    car = QuarterCar(layout, variant)
    sys_full = car.linearize()
    written = []
    for name, fig in (("layout.png", plots.draw_layout(car)),
                      ("step.png", plots.deflection_step_responses({"multibody": sys_full})),
                      ("bode.png", plots.deflection_bode({"multibody": sys_full}))):
        fig.savefig(out / name, dpi=110)
        written.append(str(out / name))
    return written


def _values(text: str) -> list[float]:
    try:
        start, stop, count = text.split(":")
        start, stop, count = float(start), float(stop), int(count)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--values must be start:stop:count, got {text!r}") from None
    if count < 2:
        raise argparse.ArgumentTypeError("--values needs a count of at least 2")
    step = (stop - start) / (count - 1)
    return [start + i * step for i in range(count)]


def _progress(i: int, n: int, label: str) -> None:
    width = 30
    done = int(width * i / n)
    print(f"\r  [{'#' * done}{'.' * (width - done)}] {i}/{n} {label}", end="" if i < n else "\n",
          file=sys.stderr, flush=True)


def main(argv=None) -> int:
    """Run the ``qcar`` command line; returns the exit code."""
    parser = argparse.ArgumentParser(prog="qcar", description="Check, report on and sweep quarter-car layouts.")
    commands = parser.add_subparsers(dest="command", required=True)

    check = commands.add_parser("check", help="validate a layout file")
    check.add_argument("layout", help="a layout TOML file or a shipped layout's name")

    report = commands.add_parser("report", help="states, modes, motion ratio and equivalent parameters")
    report.add_argument("layout")
    report.add_argument("--variant", choices=("kinematic", "compliance"), default="kinematic")
    report.add_argument("--reduction", choices=tuple(_REDUCTIONS), default="modal",
                        help="how a high-order model is reduced to 4 states (default: modal)")
    report.add_argument("--json", action="store_true", help="print the result as JSON")
    report.add_argument("--figures", metavar="DIR", help="also write layout, step and Bode figures to DIR")

    sweep = commands.add_parser("sweep", help="vary one layout quantity and report the equivalent parameters")
    sweep.add_argument("layout")
    sweep.add_argument("--param", required=True,
                       help="a layout path: hardpoints.NAME.x|y|z, strut.spring_stiffness, bodies.NAME.mass, ...")
    sweep.add_argument("--values", required=True, type=_values, help="start:stop:count")
    sweep.add_argument("--variant", choices=("kinematic", "compliance"), default="kinematic")
    sweep.add_argument("--reduction", choices=tuple(_REDUCTIONS), default="modal")
    sweep.add_argument("--json", action="store_true")

    args = parser.parse_args(argv)
    from qcar.layout import LayoutError

    try:
        layout = _load(args.layout)
        if args.command == "check":
            print(f"ok: {layout.path}\n  {layout.name}\n  template {layout.template}: {len(layout.hardpoints)} "
                  f"hardpoints, {len(layout.bodies)} bodies, {len(layout.joints)} joints, "
                  f"{len(layout.bushings)} bushing sets")
            return 0
        if args.command == "report":
            result = _report(layout, args.variant, args.reduction)
            if args.figures:
                result["figures"] = _figures(layout, args.variant, args.figures)
            if args.json:
                print(json.dumps(result, indent=2))
            else:
                _print_report(result)
            return 0
        layout.with_value(args.param, args.values[0])  # a bad path fails before the sweep starts
        rows = []
        for i, value in enumerate(args.values):
            _progress(i, len(args.values), f"{args.param} = {value:.6g}")
            result = _report(layout.with_value(args.param, value), args.variant, args.reduction)
            rows.append({"value": value, **result["equivalent_parameters"], "motion_ratio": result["motion_ratio"]})
        _progress(len(args.values), len(args.values), "done")
        if args.json:
            print(json.dumps({"param": args.param, "rows": rows}, indent=2))
        else:
            keys = ["value", "ks", "bs", "ms", "mu", "kt", "motion_ratio"]
            print("  ".join(f"{k:>12}" for k in keys))
            for row in rows:
                print("  ".join(f"{row[k]:>12.6g}" for k in keys))
        return 0
    except LayoutError as error:
        print(f"qcar: invalid layout: {error}", file=sys.stderr)
        return 1
    except ValueError as error:
        print(f"qcar: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
