"""Writing the tools' output files safely, and telling whether two names are one file.

Every tool that writes a file (export's MCAP, replay's video and stills, plot's figures, report's
HTML, sweep's table, figures and run files, the path designer's YAML and preview, the Bezier
checker's figures) writes it through `writing` (or `write_bytes` / `write_text`), which looks at
what the name is when the output is ready:

- a regular file (through a symlink: the file it names) or a name not there yet: the writer writes
  a temporary file in the same folder (``.STEM.XXXXXXXX.tmp.SUFFIX``), which is renamed over the output
  when it is complete (atomic: a reader sees the old file or the new one, never half of one; an
  error or Ctrl-C leaves the old file as it was and removes the temporary one). A new file gets
  the usual permissions (0666 less the umask), a replaced one keeps its own;
- a device node (character or block) or a FIFO: written in place, never renamed over or unlinked.
  The writer writes a temporary file in a private temporary folder (so writers that seek work:
  the MP4 muxer, MCAP's, matplotlib's PDF), whose bytes are then copied into the node; a FIFO whose
  reader goes away is an error (BrokenPipeError), not a signal;
- a folder, a socket, an empty name, a name in a folder that does not exist: refused with
  OutputError (a ValueError: the tools print its one line and exit 2).

`check_output` is the same look, done before the work starts, so that a bad output name is refused
before a long render. `check_distinct` refuses two options that name one file by meaning rather
than by spelling (``./x`` and ``x``, an absolute path, a symlink, a hard link; the file there yet
or not); `remove_regular` unlinks a stale output only when it is a regular file.
"""
from __future__ import annotations

import contextlib
import os
import pathlib
import shutil
import stat
import tempfile


class OutputError(ValueError):
    """An output the tool will not write: the message names the option and the path."""


def _label(what, path):
    return f"{what} {os.fspath(path)}" if what else f"'{os.fspath(path)}'"


def _stat(path):
    """os.stat (through a symlink: what the name leads to), None when there is nothing."""
    try:
        return os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        return None


def kind(path, what=""):
    """What the output name is: 'new' (nothing there yet), 'file' (a regular file) or 'node' (a
    device node or a FIFO, written in place). OutputError for an empty name, a folder, a socket or
    a name whose folder does not exist."""
    text = os.fspath(path)
    if text == "":
        raise OutputError(f"{what + ': ' if what else ''}an empty file name")
    st = _stat(text)
    if st is None:
        if os.path.islink(text):  # a dangling symlink: the file it names is created
            text = os.path.realpath(text)
        parent = os.path.dirname(text) or "."
        if not os.path.isdir(parent):
            raise OutputError(f"{_label(what, path)}: the folder {parent} does not exist")
        return "new"
    if stat.S_ISREG(st.st_mode):
        return "file"
    if stat.S_ISDIR(st.st_mode):
        raise OutputError(f"{_label(what, path)} is a folder: give a file name")
    if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode) or stat.S_ISFIFO(st.st_mode):
        return "node"
    raise OutputError(f"{_label(what, path)} is a socket (or another kind of file that cannot be written): "
                      "give a file name")


check_output = kind  # the look before the work: kind(path, what), raising OutputError


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _target(path):
    """The name whose file is replaced: the file a symlink names (the link stays a link)."""
    text = os.fspath(path)
    return os.path.realpath(text) if os.path.islink(text) else text


@contextlib.contextmanager
def writing(path, what=""):
    """Yields a temporary pathlib.Path for the writer to create and fill (by name or with open(...,
    'wb')); when the block ends without an exception the output `path` is made of it as the module's
    docstring says (renamed over a regular file or a new name, copied into a device node or FIFO).
    The temporary file is removed whatever happens; the output is never unlinked."""
    k = kind(path, what)
    private = None
    if k == "node":
        private = tempfile.mkdtemp(prefix="quadctl-output-")
        tmp = pathlib.Path(private) / (os.path.basename(os.fspath(path)) or "output")
        tmp.touch()
    else:
        target = _target(path)
        # the output's suffix kept last: writers that take a name choose the format by it
        base = os.path.basename(target)
        stem, dot, suffix = base.rpartition(".")
        stem, suffix = (stem, dot + suffix) if stem else (base, "")
        fd, name = tempfile.mkstemp(prefix=f".{stem}.", suffix=f".tmp{suffix}", dir=os.path.dirname(target) or ".")
        os.close(fd)
        tmp = pathlib.Path(name)
    try:
        yield tmp
        _commit(tmp, path, what)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()  # ours: a regular file we created (gone already when renamed)
        if private is not None:
            shutil.rmtree(private, ignore_errors=True)


def _commit(tmp, path, what):
    """Makes the output `path` of the finished temporary file `tmp` (again looking at what `path`
    is now: a node that appeared meanwhile is written in place, not renamed over)."""
    k = kind(path, what)
    if k == "node":
        _copy_into_node(tmp, path, what)
        return
    target = _target(path)
    st = _stat(target)
    if st is not None and stat.S_ISREG(st.st_mode):
        os.chmod(tmp, stat.S_IMODE(st.st_mode))
        if os.geteuid() == 0 and (st.st_uid, st.st_gid) != (os.geteuid(), os.getegid()):
            with contextlib.suppress(OSError):
                os.chown(tmp, st.st_uid, st.st_gid)
    else:
        os.chmod(tmp, 0o666 & ~_umask())
    with open(tmp, "rb+") as f:  # on the disk before it takes the output's name
        os.fsync(f.fileno())
    if os.path.dirname(os.path.abspath(tmp)) != os.path.dirname(os.path.abspath(target)):
        raise OutputError(f"{_label(what, path)}: the temporary file is not in the output's folder")
    os.replace(tmp, target)


def _copy_into_node(tmp, path, what):
    """The bytes of `tmp` written into the device node or FIFO `path`, in place: opened without
    O_CREAT (nothing is created if the node went away) and checked to be a node once open."""
    try:
        fd = os.open(os.fspath(path), os.O_WRONLY | os.O_NOCTTY | os.O_CLOEXEC)
        with open(fd, "wb", closefd=True) as out:
            st = os.fstat(out.fileno())
            if stat.S_ISREG(st.st_mode) or stat.S_ISDIR(st.st_mode):  # replaced meanwhile
                raise OutputError(f"{_label(what, path)} changed while it was written: not written")
            with open(tmp, "rb") as src:
                shutil.copyfileobj(src, out, 1 << 20)
    except OSError as e:  # /dev/full: ENOSPC; a FIFO whose reader went away: EPIPE (SIGPIPE is ignored)
        raise OutputError(f"{_label(what, path)}: cannot write: {e.strerror or e}") from None


def write_bytes(path, data: bytes, what=""):
    """`data` as the output `path` (writing)."""
    with writing(path, what) as tmp:
        tmp.write_bytes(data)


def write_text(path, text: str, what="", encoding="utf-8"):
    """`text` as the output `path` (writing)."""
    write_bytes(path, text.encode(encoding), what)


def remove_regular(path, what=""):
    """Removes a stale output before a run writes it anew: a regular file (or a symlink) is
    unlinked, a missing one is fine; anything else (a device node, a FIFO, a folder) is left alone
    and refused with OutputError."""
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return
    if stat.S_ISREG(st.st_mode) or stat.S_ISLNK(st.st_mode):
        os.unlink(path)
        return
    raise OutputError(f"{_label(what, path)} is not a regular file: not removed")


# ---- one file by meaning ---------------------------------------------------------------------------
def identity(path):
    """What a name means as a file: ('inode', device, inode) when it exists (through symlinks; hard
    links share it), else ('name', its absolute path with the symlinks of its folders resolved)."""
    text = os.fspath(path)
    try:
        st = os.stat(text)
        return ("inode", st.st_dev, st.st_ino)
    except OSError:
        return ("name", os.path.realpath(os.path.abspath(text)))


def same_file(a, b) -> bool:
    """True when the names a and b are one file, whether it exists yet or not."""
    return identity(a) == identity(b)


def check_distinct(named):
    """OutputError unless the (what, path) pairs name different files; pairs whose path is None
    are left out. An empty name is refused too (the tool's options take file names)."""
    seen = {}
    for what, path in named:
        if path is None:
            continue
        if os.fspath(path) == "":
            raise OutputError(f"{what}: an empty file name")
        key = identity(path)
        if key in seen:
            other_what, other = seen[key]
            raise OutputError(f"{other_what} {os.fspath(other)} and {what} {os.fspath(path)} name the same "
                              "file: give another name")
        seen[key] = (what, path)
