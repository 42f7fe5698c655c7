"""Make the checkout's ``src/`` importable when the package is not installed (benchmarks/ is not)."""
import os
import sys

SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "src")
if os.path.isdir(SRC) and os.path.abspath(SRC) not in map(os.path.abspath, sys.path):
    sys.path.insert(0, os.path.abspath(SRC))
