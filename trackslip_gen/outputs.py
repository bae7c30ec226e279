"""Safe outputs: write only where trackslip-gen may, atomically, and never lose a file.

A directory output (a simulation run, the derivation audit, one folder of generated code,
the report page) is written whole into a temporary sibling ``.NAME.tmp-XXXX`` and renamed
into place when it is complete. The target must not exist yet, be empty, or hold nothing
but what trackslip-gen wrote there before, as listed in its marker file `MARKER`;
anything else is an `OutputError` and nothing is touched. A single-file output (a
benchmark's JSON) is written to a temporary sibling and renamed too, and may replace only
a file that the marker of its folder lists. Symlinks in a target path are resolved (the
real directory is written), never moved. On any failure, Ctrl-C or SIGTERM (see
`signals_raised`) the temporary is removed and the previous output stays intact.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

MARKER = ".trackslip-output"
SIGNATURE = "trackslip-gen"
_CACHE = "__pycache__"  # Python's byte code of a generated module: ours too
_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class OutputError(ValueError):
    """An output path trackslip-gen must not write to (bad input: exit status 2)."""


class Interrupted(BaseException):
    """SIGINT or SIGTERM arrived; raised from the handler so that clean-ups run."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


@contextmanager
def signals_raised() -> Iterator[None]:
    """SIGINT and SIGTERM raise `Interrupted` inside the block (so that clean-ups run);
    the previous handlers come back after it. Main thread only."""

    def handler(signum: int, _frame: object) -> None:
        raise Interrupted(signum)

    saved = {signum: signal.signal(signum, handler) for signum in _SIGNALS}
    try:
        yield
    finally:
        for signum, previous in saved.items():
            signal.signal(signum, previous)


def target_directory(out: Path) -> Path:
    """The real directory ``out`` names, checked to be writable by trackslip-gen."""
    _refuse_dangling(out)
    target = Path(os.path.abspath(out)).resolve()
    if target.parent == target:
        raise OutputError(f"{out} is the root of the file system; choose a new or empty folder")
    cwd = Path.cwd().resolve()
    if target == cwd or target in cwd.parents:
        raise OutputError(f"{out} contains the current directory; choose a new or empty folder")
    if target.exists() and not target.is_dir():
        raise OutputError(f"{out} exists and is not a directory")
    if target.is_dir() and not _owned(target):
        raise OutputError(f"{out} holds files that trackslip-gen did not write (no {MARKER} "
                          "listing them); choose a new or empty folder")
    return target


def _refuse_dangling(out: Path) -> None:
    """A symlink in ``out`` whose target does not exist is refused: following it would
    create folders wherever the link points (e.g. at the root of the file system)."""
    path = Path(os.path.abspath(out))
    for part in (path, *path.parents):
        if part.is_symlink() and not part.exists():
            raise OutputError(f"{out}: {part} is a symlink to {os.readlink(part)}, which does not "
                              "exist; choose a real folder")


def _umask() -> int:
    """The process's umask: read from /proc where it can be (setting it to read it, as
    ``os.umask`` must, would race with the threads of a Dask client)."""
    try:
        status = Path("/proc/self/status").read_text(encoding="ascii")
        return int(next(line.split()[1] for line in status.splitlines() if line.startswith("Umask:")), 8)
    except (OSError, StopIteration, ValueError, IndexError):
        mask = os.umask(0o022)
        os.umask(mask)
        return mask


def _as_umask_allows(path: Path | str, directory: bool) -> None:
    """Give ``path`` (made by tempfile, mode 700 or 600) the mode the user's umask gives a
    new folder or file, as ``mkdir`` and ``open`` would."""
    os.chmod(path, (0o777 if directory else 0o666) & ~_umask())


@contextmanager
def staged_directory(out: Path) -> Iterator[Path]:
    """A temporary sibling of ``out`` to write into, renamed to ``out`` (replacing an
    earlier output of trackslip-gen) when the block succeeds, removed when it fails."""
    target = target_directory(out)
    _make_parents(target, out)
    staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.parent))
    try:
        _as_umask_allows(staging, directory=True)
        yield staging
        _write_marker(staging, _listing(staging))
        with _signals_deferred():
            _swap(staging, target, out)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def json_target(path: Path) -> Path:
    """The real path a `write_json` to ``path`` writes, checked (nothing is written)."""
    if path.name in ("", ".", ".."):
        raise OutputError(f"{path} is not a file name")
    target = Path(os.path.abspath(path)).resolve()
    if target.exists() and not _signed(target):
        raise OutputError(f"{path} exists and trackslip-gen did not write it; choose another path")
    return target


def write_json(path: Path, data: dict) -> Path:
    """Write ``data`` as JSON to ``path`` atomically, signed ``"written_by":
    "trackslip-gen"``; an existing file is replaced only if it carries that signature.
    Returns the real path written."""
    target = json_target(path)
    _make_parents(target, path)
    return replace_file(target, json.dumps({"written_by": SIGNATURE, **data}, indent=2) + "\n")


def replace_file(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary sibling and a rename (the caller
    has checked that an existing ``path`` is trackslip-gen's); returns ``path``."""
    target = Path(os.path.abspath(path)).resolve()
    handle, partial = tempfile.mkstemp(prefix=f".{target.name}.tmp-", dir=target.parent)
    try:
        _as_umask_allows(partial, directory=False)
        with os.fdopen(handle, "w", encoding="utf-8", newline="\n") as stream:
            stream.write(text)
        with _signals_deferred():
            os.replace(partial, target)
    finally:
        if os.path.exists(partial):
            os.unlink(partial)
    return path


def register(directory: Path, names: list[str]) -> None:
    """Add ``names`` (relative POSIX paths) to the marker of ``directory``, creating it: an
    output written in place file by file (a sweep's batches, for resume) lists each file
    before it is written, so that an interrupted output stays trackslip-gen's."""
    files = _marker_files(directory) | set(names)
    with _signals_deferred():
        _write_marker(directory, sorted(files))


def _signed(path: Path) -> bool:
    try:
        return json.loads(path.read_text(encoding="utf-8")).get("written_by") == SIGNATURE
    except (OSError, ValueError, AttributeError):
        return False


def _make_parents(target: Path, out: Path) -> None:
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise OutputError(f"cannot create {out}: a parent folder is a file") from None


def _swap(staging: Path, target: Path, out: Path) -> None:
    """Move the finished staging directory to target; the old output is deleted last."""
    if not target.exists():
        os.replace(staging, target)
        return
    if not _owned(target):  # it changed while we worked
        raise OutputError(f"{out} changed during the run and now holds files that "
                          "trackslip-gen did not write; the new output was discarded")
    old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=target.parent))
    os.replace(target, old)  # onto the empty directory just made
    os.replace(staging, target)
    shutil.rmtree(old)


def _owned(directory: Path) -> bool:
    """True when every entry of ``directory`` is one trackslip-gen wrote (or it is empty)."""
    entries = _listing(directory, with_directories=True)
    if not entries:
        return True
    listed = _marker_files(directory)
    allowed = {MARKER} | listed | {parent.as_posix() for name in listed
                                   for parent in Path(name).parents if parent != Path(".")}
    return all(name in allowed or _is_byte_code(name) for name in entries)


def _is_byte_code(name: str) -> bool:
    parts = Path(name).parts
    return parts[-1] == _CACHE or (len(parts) >= 2 and parts[-2] == _CACHE and name.endswith(".pyc"))


def _listing(directory: Path, with_directories: bool = False) -> list[str]:
    """Relative POSIX paths of the files (and sub-folders) below ``directory``, sorted;
    symlinks are listed, not followed; the marker and byte code are left out."""
    names = []
    for root, folders, files in os.walk(directory):
        base = Path(root).relative_to(directory)
        chosen = files + (folders if with_directories else [])
        names += [(base / name).as_posix() for name in chosen]
    return sorted(name for name in names if name != MARKER and not _is_byte_code(name))


def _marker_files(directory: Path) -> set[str]:
    """The files the marker of ``directory`` lists (empty without a readable marker)."""
    try:
        data = json.loads((directory / MARKER).read_text(encoding="utf-8"))
        files = data["files"] if data.get("written_by") == SIGNATURE else []
    except (OSError, ValueError, TypeError, KeyError, AttributeError):
        return set()
    return {name for name in files if isinstance(name, str)}


def _write_marker(directory: Path, files: list[str]) -> None:
    """The marker listing ``files``: deterministic, so committed outputs reproduce."""
    text = json.dumps({"written_by": SIGNATURE, "files": files}, indent=1) + "\n"
    partial = directory / f"{MARKER}.tmp"
    partial.write_text(text, encoding="utf-8")
    os.replace(partial, directory / MARKER)


@contextmanager
def _signals_deferred() -> Iterator[None]:
    """Hold SIGINT/SIGTERM while renames run, so that no half-swapped state is left."""
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def write_tree(root: Path, tree: dict[str, dict[str, str]]) -> list[Path]:
    """Each ``folder → {file: text}`` of ``tree`` as the directory ``root/folder``, replaced
    whole (`staged_directory`); returns the paths written, in the tree's order."""
    if root.exists() and not root.is_dir():
        raise OutputError(f"{root} exists and is not a directory")
    written = []
    for folder, files in tree.items():
        with staged_directory(root / folder) as staging:
            for name, text in files.items():
                (staging / name).parent.mkdir(exist_ok=True)  # a file in a subfolder: "skid_est/x.c"
                (staging / name).write_text(text, encoding="utf-8", newline="\n")
        written += [root / folder / name for name in files]
    return written
