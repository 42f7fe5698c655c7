"""Fleet steps for N = 10 to 10 000 UAVs, and the BlueSky ring when installed.

Usage: python benchmarks/bench_fleet.py [--quick] [--json FILE] [--no-bluesky]
(the same as `uavdaa bench --only fleet-10,fleet-100,fleet-1000,fleet-10000,bluesky`).
"""
import sys

import _setup  # noqa: F401

from uavdaa.bench import main

if __name__ == "__main__":
    sys.exit(main(["--only", "fleet-10,fleet-100,fleet-1000,fleet-10000,bluesky"] + sys.argv[1:]))
