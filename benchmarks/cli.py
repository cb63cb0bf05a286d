"""Wall time of the qcar command line (a script, not a test).

Usage: .venv/bin/python benchmarks/cli.py

Targets on 2 cores: `qcar report` on a shipped layout under 3 s, start-up
included; a 20-point sweep under 20 s.
"""

import subprocess
import sys
import time


def wall(*args):
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "qcar", *args], check=True, capture_output=True)
    return time.perf_counter() - start


if __name__ == "__main__":
    for layout in ("double_wishbone", "macpherson", "coaxial"):
        print(f"qcar report {layout:<16} {wall('report', layout):6.2f} s")
    print(f"qcar report double_wishbone --variant compliance {wall('report', 'double_wishbone', '--variant', 'compliance'):6.2f} s")
    print(f"qcar sweep, 20 points                {wall('sweep', 'double_wishbone', '--param', 'hardpoints.strut_lower.y', '--values', '0.66:0.74:20'):6.2f} s")
