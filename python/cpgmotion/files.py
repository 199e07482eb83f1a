"""Files the package reads and writes, and the CLI's formats.

Inputs read here (a roles file, a control script, a model file) must be regular files of
at most :data:`INPUT_SIZE_LIMIT` bytes of UTF-8 text (:func:`read_text_input`).

Outputs (:func:`atomic_writes`, :func:`atomic_write`) are written atomically: into a
temporary file ``.NAME.*.tmp`` beside the file, renamed over it only once everything was
written, so an error leaves the file as it was and no temporary file. An output may be a
regular file or a path that does not exist yet (its folder must exist); a symlink is
followed and its target replaced, so the link stays a link; a character device or FIFO
(``/dev/null``, ``/dev/stdout``, a named pipe) is written into directly, as a stream, and
stays what it is; anything else (a folder, a socket, a block device) is refused. Several
outputs of one command are checked before any is written and are renamed into place
together after all of them were written: all of them or none.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import stat
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import IO, Callable, Iterator, Literal, Sequence

from ._native import CpgmotionIOError, FileFormatError
from .engine import Trace

#: Largest text input read (a roles file, a control script, a model file), bytes (64 MiB).
INPUT_SIZE_LIMIT = 64 * 2**20
_MIB = INPUT_SIZE_LIMIT // 2**20

Mode = Literal["w", "wb"]


class FileError(CpgmotionIOError):
    """An output the package refuses or cannot write; ``str()`` is one line naming it."""


def _kind(mode: int) -> str:
    """What a file that is not regular is, for a message (``a folder``, ``a FIFO``...)."""
    kinds = (
        (stat.S_ISDIR, "a folder"),
        (stat.S_ISFIFO, "a FIFO"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    )
    return next((name for test, name in kinds if test(mode)), "an unknown kind of file")


def read_text_input(path: Path, what: str) -> str:
    """The text of the input file ``path``, a ``what`` (``roles file``, ``control
    script``, ``cpgmotion model``) for the messages.

    Only a regular file of at most :data:`INPUT_SIZE_LIMIT` bytes of UTF-8 is read; a
    FIFO or a device is refused before it is opened (so neither hangs nor grows without
    bound). Every refusal is one line naming the file: CpgmotionIOError when the file
    cannot be read (missing, not regular, too large), FileFormatError when it is not text.
    """
    path = Path(path)
    try:
        if not stat.S_ISREG(mode := os.stat(path).st_mode):
            raise CpgmotionIOError(f"{path}: not a {what}: {_kind(mode)}, not a regular file")
        # O_NONBLOCK: should the path have become a FIFO since, opening it does not wait.
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
        with os.fdopen(fd, "rb") as fh:
            opened = os.fstat(fd)
            if not stat.S_ISREG(opened.st_mode):
                raise CpgmotionIOError(f"{path}: not a {what}: {_kind(opened.st_mode)}, not a regular file")
            if opened.st_size > INPUT_SIZE_LIMIT:
                raise CpgmotionIOError(
                    f"{path}: {opened.st_size} bytes, more than the limit of {INPUT_SIZE_LIMIT} ({_MIB} MiB)"
                )
            data = fh.read(INPUT_SIZE_LIMIT + 1)
    except CpgmotionIOError:
        raise
    except OSError as exc:
        raise CpgmotionIOError(f"{path}: {exc.strerror or exc}") from None
    if len(data) > INPUT_SIZE_LIMIT:
        raise CpgmotionIOError(f"{path}: more than the limit of {INPUT_SIZE_LIMIT} bytes ({_MIB} MiB)")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise FileFormatError(f"{path}: not a {what}: not UTF-8 text (byte {exc.start}: {exc.reason})") from None


@dataclass(frozen=True)
class Output:
    """Where an output named ``named`` goes: ``path``, the file itself (a symlink's target,
    resolved); ``stream`` when it is a character device or FIFO, written into directly."""

    named: Path
    path: Path
    stream: bool


def check_output(path: Path) -> Output:
    """Checks that ``path`` can be written as an output (see the module's rules).

    Raises FileError (one line naming ``path``) otherwise; writes nothing.
    """
    named = Path(path)
    try:
        mode = os.stat(named).st_mode
    except FileNotFoundError:
        mode = None
    except OSError as exc:
        raise FileError(f"{named}: cannot be written: {exc.strerror or exc}") from None
    if mode is not None and (stat.S_ISCHR(mode) or stat.S_ISFIFO(mode)):
        # Opened by the name given: /dev/stdout's target (/proc/self/fd/1) may be a pipe.
        return Output(named, named, True)
    target = Path(os.path.realpath(named))
    if mode is not None and not stat.S_ISREG(mode):
        raise FileError(f"{named}: cannot be written: {_kind(mode)}, not a regular file, character device or FIFO")
    if not target.parent.is_dir():
        raise FileError(f"{named}: cannot be written: the folder {target.parent} does not exist")
    if not os.access(target.parent, os.W_OK | os.X_OK):
        raise FileError(f"{named}: cannot be written: the folder {target.parent} is not writable")
    return Output(named, target, False)


def check_outputs(paths: Sequence[Path | None]) -> list[Output]:
    """Checks every output (``None``: no such output) before anything is written.

    Raises FileError naming the first that cannot be written, or one named twice.
    """
    outputs = [check_output(p) for p in paths if p is not None]
    files = [o.path for o in outputs if not o.stream]
    for output in outputs:
        if not output.stream and files.count(output.path) > 1:
            raise FileError(f"{output.named}: named as two outputs")
    return outputs


class Stopped(BaseException):
    """SIGTERM or SIGHUP (see :func:`stop_on_signals`): a BaseException, as
    KeyboardInterrupt, so that no ``except Exception`` swallows it on its way out."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


#: Depth of the steps that a signal must not cut, and the signal that came during one.
_uninterruptible = 0
_pending: list[int] = []


def _raise_stop(signum: int) -> None:
    if signum == signal.SIGINT:
        raise KeyboardInterrupt
    for other in (signal.SIGTERM, signal.SIGHUP):  # a second one must not cut the clean-up
        signal.signal(other, signal.SIG_IGN)
    raise Stopped(signum)


def _on_signal(signum: int, _frame: FrameType | None) -> None:
    if _uninterruptible:
        _pending.append(signum)
    else:
        _raise_stop(signum)


def stop_on_signals() -> None:
    """Makes SIGTERM and SIGHUP raise :class:`Stopped` (SIGINT KeyboardInterrupt, as
    before) where the main thread is, so that every ``with`` of :func:`atomic_writes`
    on the way out removes its temporary files; inside the two steps that must not be
    cut (creating a temporary file and noting it for the clean-up; the renames) the
    signal waits until the step ends."""
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, _on_signal)


@contextmanager
def _signals_deferred() -> Iterator[None]:
    """A step that the handlers of :func:`stop_on_signals` do not cut (they act after it)."""
    global _uninterruptible
    _uninterruptible += 1
    try:
        yield
    finally:
        _uninterruptible -= 1
        if not _uninterruptible and _pending:
            signum = _pending[0]
            _pending.clear()
            _raise_stop(signum)


@contextmanager
def atomic_writes(outputs: Sequence[tuple[Path, Mode]]) -> Iterator[list[IO]]:
    """Opens every output ``(path, mode)`` (``"w"``: UTF-8 text, ``"wb"``: bytes) for
    writing, all of them or none (see the module's rules); yields the open files in the
    same order.

    Regular files are written to temporary files, renamed over their paths once the body
    ends without an error; on any error (or a signal raised as an exception) every
    temporary file is removed and every regular output is left as it was.
    """
    checked = check_outputs([path for path, _ in outputs])
    opened: list[tuple[Output, IO, str | None]] = []
    try:
        for output, (_, mode) in zip(checked, outputs):
            encoding = None if "b" in mode else "utf-8"
            if output.stream:
                # No O_CREAT, no O_TRUNC: a device or FIFO is written into, never replaced.
                try:
                    fd = os.open(output.path, os.O_WRONLY)
                except OSError as exc:
                    raise FileError(f"{output.named}: cannot be written: {exc.strerror or exc}") from None
                opened.append((output, os.fdopen(fd, mode, encoding=encoding), None))
                continue
            # Signals wait until the temporary file is on the list that the clean-up removes.
            with _signals_deferred():
                try:
                    fd, temporary = tempfile.mkstemp(
                        dir=output.path.parent, prefix=f".{output.path.name}.", suffix=".tmp"
                    )
                except OSError as exc:
                    raise FileError(f"{output.named}: cannot be written: {exc.strerror or exc}") from None
                opened.append((output, os.fdopen(fd, mode, encoding=encoding), temporary))
        try:
            yield [fh for _, fh, _ in opened]
            for _, fh, _ in opened:
                fh.close()
        except OSError as exc:
            # A failed write or flush (a full disk, a closed pipe) names no file: name the outputs.
            if exc.errno is None or exc.filename is not None:
                raise
            names = ", ".join(str(o.named) for o, _, _ in opened)
            raise FileError(f"{names}: cannot be written: {exc.strerror or exc}") from None
        umask = os.umask(0)
        os.umask(umask)
        with _signals_deferred():  # the renames are not interrupted half way
            for output, _, tmp in opened:
                if tmp is not None:
                    os.chmod(tmp, 0o666 & ~umask)
                    os.replace(tmp, output.path)
    except BaseException:
        for _, fh, tmp in opened:
            with contextlib.suppress(OSError):
                fh.close()
            if tmp is not None:
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(tmp)
        raise


@contextmanager
def atomic_write(path: Path, mode: Mode = "w") -> Iterator[IO]:
    """Opens ``path`` for writing as the one output of :func:`atomic_writes`.

    On any error ``path`` is left as it was and no temporary file remains.
    """
    with atomic_writes([(Path(path), mode)]) as (fh,):
        yield fh


def check_output_folder(path: Path) -> None:
    """Checks that ``path`` is a folder or can be created as one; FileError otherwise."""
    path = Path(path)
    existing = next(p for p in (path, *path.parents) if p.exists() or p.is_symlink())
    if not existing.is_dir():
        raise FileError(f"{path}: cannot be written: {existing} is not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise FileError(f"{path}: cannot be written: the folder {existing} is not writable")


@contextmanager
def output_folder(path: Path) -> Iterator[Path]:
    """The folder ``path``, created with its missing parents; on an error in the body the
    folders created here are removed again, so a failed run leaves no empty folder."""
    path = Path(path)
    check_output_folder(path)
    missing = [p for p in (path, *path.parents) if not (p.exists() or p.is_symlink())]
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise FileError(f"{path}: cannot be created: {exc.strerror or exc}") from None
    try:
        yield path
    except BaseException:
        for folder in missing:
            with contextlib.suppress(OSError):
                folder.rmdir()
        raise


def write_files(folder: Path, files: Sequence[tuple[Path, Mode, Callable[[IO], object]]]) -> None:
    """Writes every ``(path, mode, write)`` (``write(file)`` writes its content) into
    ``folder``, created if missing: all of them or none, as :func:`atomic_writes`, and a
    folder created here is removed again if the writing fails."""
    with output_folder(folder), atomic_writes([(path, mode) for path, mode, _ in files]) as opened:
        for (_, _, write), fh in zip(files, opened):
            write(fh)


@contextmanager
def staged_folder(path: Path) -> Iterator[Path]:
    """A temporary folder ``.NAME.*.tmp`` beside the folder ``path`` to write a run's
    files into; when the body ends without an error they are moved into ``path``
    (created if missing) all together as by :func:`atomic_writes`. On any error the
    temporary folder is removed and ``path`` is left as it was."""
    path = Path(path)
    check_output_folder(path)
    # Beside the folder's real place, so that moving the files in is a rename.
    parent = next(p for p in Path(os.path.realpath(path)).parents if p.exists())
    try:
        work = Path(tempfile.mkdtemp(dir=parent, prefix=f".{path.name}.", suffix=".tmp"))
    except OSError as exc:
        raise FileError(f"{path}: cannot be written: {exc.strerror or exc}") from None
    try:
        yield work
        names = sorted(p.name for p in work.iterdir())
        with output_folder(path):
            outputs = check_outputs([path / name for name in names])
            for output in outputs:
                if output.stream:
                    raise FileError(
                        f"{output.named}: cannot be written: {_kind(os.stat(output.path).st_mode)} in the output folder"
                    )
            with _signals_deferred():
                for name, output in zip(names, outputs):
                    os.replace(work / name, output.path)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def number_text(value: int) -> str:
    """A whole number as messages show it: up to 15 digits as it is, longer ones in short
    form (``1e+300``, never hundreds of digits)."""
    return str(value) if abs(value) < 10**15 else f"{value:.6g}"


def write_theta_csv(trace: Trace, out: IO[str]) -> None:
    """Writes ``t,theta_<controller>,...`` then one row per sample.

    Values are written as the shortest text that reads back as the same float64, so a
    reader recovers ``trace.time`` (s) and ``trace.theta`` (rad) exactly.
    """
    out.write(",".join(["t", *(f"theta_{name}" for name in trace.controller_names)]) + "\n")
    for t, row in zip(trace.time.tolist(), trace.theta.tolist()):
        out.write(",".join(map(repr, [t, *row])) + "\n")
