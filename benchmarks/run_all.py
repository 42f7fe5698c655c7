"""Every benchmark: the table of docs/performance.md.

Usage: python benchmarks/run_all.py [--quick] [--json FILE] [--bluesky | --no-bluesky] [--only GROUPS]
(the same as `uavdaa bench`).
"""
import sys

import _setup  # noqa: F401

from uavdaa.bench import main

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
