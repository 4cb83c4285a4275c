"""Reading the tools' input files with a size limit, and one-line messages about bad ones.

The files a tool reads whole (a sweep spec, a path file, a run configuration, a summary JSON, the
Bezier checker's limits file, the URDF of the MCAP export) are read by `read_text`: at most
MAX_TEXT_BYTES (1 MB; a URDF MAX_MODEL_BYTES, 16 MB), so that a huge file or an endless one
(/dev/zero, a FIFO that never ends) is refused after reading the limit rather than filling the
memory; text that is not UTF-8 (a binary file) is refused naming the first bad byte. LCM logs
are not read whole but streamed, with no size limit (lcm_log.check_log says what a log must be).
Every refusal is an InputError (a ValueError) naming the option and the file, one line, which
the tools print and exit 2 on. `brief` quotes a bad value in a message: at most 100 characters.
"""
from __future__ import annotations

import os
import stat

MAX_TEXT_BYTES = 1 << 20    # specs, path files, configurations, summaries, limits files
MAX_MODEL_BYTES = 16 << 20  # a URDF read by a tool (go1.urdf: 13 kB)
QUOTE_CHARS = 100           # at most this much of a bad value in a message


class InputError(ValueError):
    """An input file the tool will not read: the message names the option and the path."""


def size_text(n):
    return f"{n >> 20} MB" if n >= 1 << 20 and n % (1 << 20) == 0 else f"{n} bytes"


def brief(value, limit=QUOTE_CHARS):
    """repr(value) (a str as it is, quoted) cut to about `limit` characters: '...' and the full
    length say what was left out."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(text)} characters)"


def brief_text(text, limit=QUOTE_CHARS):
    """str(text) cut to about `limit` characters (unquoted; '...' and the full length when cut)."""
    text = str(text)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def one_line(message, limit=4 * QUOTE_CHARS):
    """A message as one line (its lines joined), each word of it cut to about QUOTE_CHARS
    characters (a huge value quoted by a loader, the C++ ones included) and the whole to about
    `limit`."""
    words = [w if len(w) <= QUOTE_CHARS + 20 else f"{w[:QUOTE_CHARS]}...({len(w)} characters)"
             for w in str(message).split()]
    text = " ".join(words)
    return text if len(text) <= limit else text[:limit] + "..."


def _label(what, path):
    return f"{what} '{os.fspath(path)}'" if what else f"'{os.fspath(path)}'"


def check_input(path, what=""):
    """The stat of an input name that can be read: InputError for an empty name, a missing file,
    a folder or a socket."""
    text = os.fspath(path)
    if text == "":
        raise InputError(f"{what + ': ' if what else ''}an empty file name")
    try:
        st = os.stat(text)
    except OSError as e:  # the C++ loaders' words, and the system's
        raise InputError(f"{_label(what, path)}: cannot open the file: {e.strerror}") from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(f"{_label(what, path)} is a folder, not a file")
    if stat.S_ISSOCK(st.st_mode):
        raise InputError(f"{_label(what, path)} is a socket, not a file")
    return st


def read_bytes(path, what="", limit=MAX_TEXT_BYTES):
    """The bytes of an input file of at most `limit` bytes (a regular file, or a device or FIFO
    read until its end or until it passes the limit). InputError otherwise."""
    st = check_input(path, what)
    if stat.S_ISREG(st.st_mode) and st.st_size > limit:
        raise InputError(f"{_label(what, path)} is {st.st_size} bytes, more than the limit of {size_text(limit)}")
    try:
        with open(path, "rb") as f:
            data = f.read(limit + 1)
    except OSError as e:
        raise InputError(f"{_label(what, path)}: cannot read the file: {e.strerror or e}") from None
    if len(data) > limit:
        raise InputError(f"{_label(what, path)} is more than the limit of {size_text(limit)} (read no further)")
    return data


def read_text(path, what="", limit=MAX_TEXT_BYTES):
    """read_bytes as UTF-8 text; a file that is not (binary garbage) is refused naming the byte."""
    data = read_bytes(path, what, limit)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(f"{_label(what, path)} is not text (not UTF-8: byte 0x{data[e.start]:02x} at offset "
                         f"{e.start})") from None


def load_yaml(path, what="", limit=MAX_TEXT_BYTES):
    """The YAML document of an input file (yaml.safe_load of read_text): InputError when it is
    not valid YAML (the parser's message on one line) or nests too deeply to read."""
    import yaml
    text = read_text(path, what, limit)
    if "\x00" in text:
        raise InputError(f"{_label(what, path)} is not text (a NUL byte at offset {text.index(chr(0))})")
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise InputError(f"{_label(what, path)} is not valid YAML: {one_line(e)}") from None
    except RecursionError:
        raise InputError(f"{_label(what, path)} nests too deeply to read") from None


def load_json(path, what="", limit=MAX_TEXT_BYTES):
    """The JSON document of an input file: InputError when it is not valid JSON or nests too
    deeply."""
    import json
    text = read_text(path, what, limit)
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise InputError(f"{_label(what, path)} is not valid JSON: {e.msg} (line {e.lineno} column {e.colno})") \
            from None
    except RecursionError:
        raise InputError(f"{_label(what, path)} nests too deeply to read") from None
