"""Reading files as bytes, text or JSON, with every failure turned into ImportFormatError."""

from __future__ import annotations

import gzip
import json
import os
import zlib
from pathlib import Path

from .errors import ImportFormatError

NO_DOC = object()  # "no parsed document given: read the file"


def inner_name(path: str | os.PathLike) -> str:
    """The file's name without a trailing ``.gz`` (``rega_zh.json.gz`` -> ``rega_zh.json``)."""
    name = Path(path).name
    return name[:-3] if name.lower().endswith(".gz") else name


def read_bytes(path: str | os.PathLike) -> bytes:
    """The file's content, gunzipped when the name ends in ``.gz`` or the content is gzip.

    A missing or unreadable file raises the usual ``OSError``: that is not a format problem.
    """
    raw = Path(path).read_bytes()
    if raw[:2] == b"\x1f\x8b" or Path(path).name.lower().endswith(".gz"):
        try:
            raw = gzip.decompress(raw)
        except (OSError, EOFError, zlib.error) as exc:
            raise ImportFormatError(path, f"not a readable gzip file ({exc})") from None
    return raw


def read_text(path: str | os.PathLike) -> str:
    """The file decoded as UTF-8 (a byte-order mark is dropped); empty files are an error."""
    raw = read_bytes(path)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ImportFormatError(path, f"not UTF-8 text (byte {exc.start})") from None
    if not text.strip():
        raise ImportFormatError(path, "file is empty")
    return text


def load_json(path: str | os.PathLike) -> object:
    """The file parsed as JSON; a syntax error names its line."""
    text = read_text(path)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise ImportFormatError(path, f"invalid JSON: {exc.msg} (column {exc.colno})", line=exc.lineno) from None
    except RecursionError:
        raise ImportFormatError(path, "invalid JSON: nested too deeply") from None
