"""The paper's 100-scenario DGC campaign on two processes, and engine.simulate for reference.

Usage: python benchmarks/bench_campaign.py [--quick] [--json FILE] [--no-bluesky]
(the same as `uavdaa bench --only campaign,campaign-engine`).
"""
import sys

import _setup  # noqa: F401

from uavdaa.bench import main

if __name__ == "__main__":
    sys.exit(main(["--only", "campaign,campaign-engine"] + sys.argv[1:]))
