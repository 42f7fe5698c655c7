"""Numba's on-disk cache keyed on the whole package's sources, so a cached kernel never runs stale code.

Numba keys a cached function by its own file's modification time and size only: a cached kernel
that calls kernels of other files (the fleet step calls the DGC kernel, which calls the polygon,
arc and probability kernels) would, after an edit of one of those files, load the machine code
compiled against the old version (a documented numba limitation). Here every cached function of
uavdaa gets, as its "source stamp", a SHA-256 of the package's kernel sources (every module that
uses numba and the package modules those import, `kernel_source_files`), so any edit that can change
a kernel invalidates every uavdaa cache entry, and nothing else's; an edit of the command line, the
experiments or the report keeps the cache. The locators are numba's own
(in-tree ``__pycache__``, ``NUMBA_CACHE_DIR``, the user-wide folder) with only the stamp changed;
the hash is computed once per process, when the first cached kernel is defined.
"""
from __future__ import annotations

import hashlib
import os
import re
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
_STAMP: list = []


_CACHED_KERNEL = re.compile(r"cache\s*=\s*True")
_FROM_IMPORT = re.compile(r"^\s*from (uavdaa(?:\.\w+)*) import \(?([\w\s,]+)\)?", re.M)
_IMPORT = re.compile(r"^\s*import (uavdaa(?:\.\w+)*)", re.M)


def _module_files(dotted: str) -> list:
    """The package files a dotted module name may denote (``a/b.py`` or ``a/b/__init__.py``)."""
    rel = Path(*dotted.split(".")[1:]) if "." in dotted else Path()
    out = [PACKAGE_DIR / rel.with_suffix(".py")] if rel.parts else []
    out.append(PACKAGE_DIR / rel / "__init__.py")
    return [f for f in out if f.is_file()]


def kernel_source_files() -> list:
    """The files a cached kernel can depend on: every module with a cached numba kernel, the modules
    they import from the package (where called kernels and compile-time constants come from), and this one.

    A kernel calls only compiled functions (defined where numba is imported) and freezes the globals
    it reads, which come from its own module or one it imports; so an edit elsewhere (the command
    line, the experiments, the report, docs) cannot change machine code and keeps the cache.
    """
    files = sorted(PACKAGE_DIR.rglob("*.py"))
    texts = {f: f.read_text(encoding="utf-8", errors="replace") for f in files}
    out = {Path(__file__).resolve()}
    for f, text in texts.items():
        if "numba" not in text or not _CACHED_KERNEL.search(text):
            continue
        out.add(f)
        for m in _FROM_IMPORT.finditer(text):
            out.update(_module_files(m.group(1)))
            for name in m.group(2).replace("(", " ").replace(")", " ").split(","):
                name = name.strip().split(" ")[0]
                if name:
                    out.update(_module_files(f"{m.group(1)}.{name}"))
        for m in _IMPORT.finditer(text):
            out.update(_module_files(m.group(1)))
    return sorted(out)


def package_source_hash() -> str:
    """SHA-256 of the kernels' source files (`kernel_source_files`: paths and contents), once per process."""
    if not _STAMP:
        h = hashlib.sha256()
        for f in kernel_source_files():
            h.update(str(f.relative_to(PACKAGE_DIR)).encode())
            h.update(b"\0")
            h.update(f.read_bytes())
        _STAMP.append(h.hexdigest())
    return _STAMP[0]


def _in_package(py_file) -> bool:
    try:
        return Path(os.path.realpath(py_file)).is_relative_to(PACKAGE_DIR)
    except (TypeError, ValueError, OSError):
        return False


def _install():
    from numba.core import caching

    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl")
    bases = [getattr(caching, n, None) or getattr(caching, "_" + n, None)
             for n in ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator")]
    if any(getattr(k, "_uavdaa", False) for k in impl._locator_classes):
        return
    ours = []
    for base in bases:
        if base is None:
            continue

        class Locator(base):
            _uavdaa = True

            def get_source_stamp(self):
                return "uavdaa-sources:" + package_source_hash()

            @classmethod
            def from_function(cls, py_func, py_file):
                if not _in_package(py_file):
                    return None
                return super().from_function(py_func, py_file)

        Locator.__name__ = "Uavdaa" + base.__name__.lstrip("_")
        ours.append(Locator)
    impl._locator_classes[:0] = ours


_install()
