"""Numba's cache cannot go stale: editing a kernel that a cached kernel calls (in another file) is seen.

Numba keys a cached function on its own file only; `uavdaa.numba_cache` keys every uavdaa
kernel on the hash of all the package's sources. The test copies the package, runs a cached kernel
that calls a kernel of another file (`kinematics.arc_step_kernel` calls `geometry.angles.wrap_scalar`)
in a fresh process, edits only the called kernel, and runs again.
"""
import shutil
import subprocess
import sys
from pathlib import Path

import uavdaa

PROBE = "from uavdaa.kinematics import arc_step_kernel; print(arc_step_kernel(0.0, 0.0, 3.1, 10.0, 1.0, 0.1)[2])"


def _run(root):
    p = subprocess.run([sys.executable, "-c", PROBE],
                       capture_output=True, text=True, cwd=root, env={"PYTHONPATH": str(root), "PATH": "/usr/bin"},
                       timeout=600)
    assert p.returncode == 0, p.stderr
    return p.stdout.split()


def test_editing_a_called_kernel_invalidates_the_cache(tmp_path):
    src = Path(uavdaa.__file__).parent
    dst = tmp_path / "uavdaa"
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("__pycache__"))
    first = float(_run(tmp_path)[0])
    assert abs(first - (3.1 + 0.1 - 2 * 3.141592653589793)) < 1e-12  # wrapped to [-pi, pi)
    assert list((dst / "__pycache__").glob("kinematics.arc_step_kernel*.nbi")), "nothing was cached"
    again = float(_run(tmp_path)[0])  # from the cache
    assert again == first
    angles = dst / "geometry" / "angles.py"
    text = angles.read_text()
    assert "    r -= math.pi\n" in text
    angles.write_text(text.replace("    r -= math.pi\n", "    r -= math.pi\n    r += 1000.0\n", 1))
    edited = float(_run(tmp_path)[0])
    # the edited W(.) adds 1000 before its final "r >= pi: r -= 2 pi"
    assert edited == first + 1000.0 - 2 * 3.141592653589793, "a cached kernel ran the old code of a kernel it calls"


def test_the_cache_key_covers_the_kernels_and_what_they_import_only():
    from uavdaa.numba_cache import PACKAGE_DIR, kernel_source_files

    files = {str(f.relative_to(PACKAGE_DIR)) for f in kernel_source_files()}
    # the kernels, and what they import (the DGC kernel's constants and called kernels)
    for f in ("kinematics.py", "geometry/angles.py", "guidance/_kernel.py", "sim/fleet.py", "sim/metrics.py",
              "guidance/base.py", "numba_cache.py"):
        assert f in files, f
    # nothing a kernel can depend on: editing these keeps the compiled code
    for f in ("cli/main.py", "experiments/campaign.py", "viz/report.py"):
        assert f not in files, f


def test_editing_what_no_kernel_reads_keeps_the_key(tmp_path):
    src = Path(uavdaa.__file__).parent
    dst = tmp_path / "uavdaa"
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("__pycache__"))
    probe = "from uavdaa.numba_cache import package_source_hash; print(package_source_hash())"

    def key():
        p = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=tmp_path,
                           env={"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin"}, timeout=600)
        assert p.returncode == 0, p.stderr
        return p.stdout.strip()

    k0 = key()
    cli = dst / "cli" / "main.py"
    cli.write_text(cli.read_text() + "\n# an edit no kernel can see\n")
    assert key() == k0
    metrics = dst / "sim" / "metrics.py"
    metrics.write_text(metrics.read_text() + "\n# an edit of a kernel module\n")
    assert key() != k0
