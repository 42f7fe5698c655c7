"""Collision probability and single DGC decisions (1 to 1000 intruders).

Usage: python benchmarks/bench_decision.py [--quick] [--json FILE] [--no-bluesky]
(the same as `uavdaa bench --only pc,decision,intruders`).
"""
import sys

import _setup  # noqa: F401

from uavdaa.bench import main

if __name__ == "__main__":
    sys.exit(main(["--only", "pc,decision,intruders"] + sys.argv[1:]))
