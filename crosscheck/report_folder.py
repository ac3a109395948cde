"""A report folder written as a whole: the run builds its report in a temporary folder beside `--out`, under a
lock, and swaps it in place in one step, so `--out` always holds one complete run's report.

What a kill leaves behind at each step:
- before the swap (drawing, writing pages): the previous report untouched, and a `.<name>.tmp-*` folder beside
  it, removed by the next run on that folder;
- the swap itself is one `renameat2(RENAME_EXCHANGE)` (Linux ≥ 3.15; elsewhere two renames, between which `--out`
  is briefly absent and the previous report is whole in `.<name>.old-*`);
- after it: the new report in place, the previous one in `.<name>.tmp-*`, removed by the next run.
Files in `--out` that no run wrote (the bench's trade page, a JUnit file written there) are carried into the new
report; the previous run's own files are not (its manifest, `.crosscheck-manifest`, lists them).
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import errno
import fcntl
import glob
import json
import os
import shutil
import tempfile
from pathlib import Path
from types import TracebackType

from scenes.model import STAGES

MANIFEST = ".crosscheck-manifest"
# A report folder without a manifest (written before there was one): the names a run writes there.
RUN_NAMES = frozenset({"index.html", "results.json", "img", "candidates", "by-candidate", "junit.xml", MANIFEST})
# What other crosscheck commands write into a report folder (`crosscheck bench`): a folder holding only these
# is one of ours too.
OTHER_NAMES = frozenset({"trade.html", "bench.json"})
_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


class ReportFolderError(Exception):
    """The report folder cannot be used (another run holds it, it is not a folder): exit 2 with this message."""


class ReportFolder:
    """`with ReportFolder(out) as folder:` locks `out`, gives `folder.staging` to write into, and `publish()`
    swaps it in place; leaving the block without publishing (an error, an interrupt) removes the staging folder
    and leaves `out` as it was."""

    def __init__(self, out: Path) -> None:
        self.out = out.resolve()
        self.parent = self.out.parent
        self._prefix = f".{self.out.name}.tmp-"
        self._lock_file: int | None = None
        self._staging: Path | None = None
        self.published = False

    @property
    def staging(self) -> Path:
        assert self._staging is not None, "the staging folder exists inside the with block"
        return self._staging

    def __enter__(self) -> ReportFolder:
        if self.out.exists() and not self.out.is_dir():
            raise ReportFolderError(f"--out {self.out}: exists and is not a folder")
        try:
            self.parent.mkdir(parents=True, exist_ok=True)
            lock = os.open(self.parent / f".{self.out.name}.lock", os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as error:
            raise ReportFolderError(f"--out {self.out}: cannot create it ({error.strerror})") from None
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(lock, 32, 0).decode(errors="replace").strip() or "?"
            os.close(lock)
            raise ReportFolderError(
                f"--out {self.out}: another crosscheck run (pid {holder}) is writing this report; wait for it to "
                "end or choose another --out"
            ) from None
        os.ftruncate(lock, 0)
        os.pwrite(lock, str(os.getpid()).encode(), 0)
        self._lock_file = lock
        try:
            self._restore_interrupted_swap()
            self._check_is_a_report()
        except BaseException:
            self.__exit__(None, None, None)
            raise
        self._remove_leftovers()
        self._staging = Path(tempfile.mkdtemp(prefix=self._prefix, dir=self.parent))
        umask = os.umask(0o022)
        os.umask(umask)
        self._staging.chmod(0o777 & ~umask)  # mkdtemp's 0700 would make the report private
        return self

    def __exit__(
        self, kind: type[BaseException] | None, error: BaseException | None, trace: TracebackType | None
    ) -> None:
        if self._staging is not None and not self.published:
            shutil.rmtree(self._staging, ignore_errors=True)
        if self._lock_file is not None:
            os.close(self._lock_file)  # releases the lock
            self._lock_file = None

    def _check_is_a_report(self) -> None:
        """Replacing --out deletes what a previous run wrote: a folder that holds anything else is refused."""
        if not self.out.is_dir():
            return
        names = {entry.name for entry in self.out.iterdir()}
        if not names or MANIFEST in names or names <= OTHER_NAMES:
            return
        try:  # a report written before there was a manifest
            document = json.loads((self.out / "results.json").read_text(encoding="utf-8"))
            if isinstance(document, dict) and isinstance(document.get("scenes"), list):
                return
        except (OSError, ValueError):
            pass
        raise ReportFolderError(
            f"--out {self.out}: this folder holds files that are not a crosscheck report "
            f"({', '.join(sorted(names)[:5])}{', ...' if len(names) > 5 else ''}); the report replaces the whole "
            "folder, so choose a new or empty one"
        )

    def _restore_interrupted_swap(self) -> None:
        """A run killed between the two renames of the fallback swap left --out absent and the previous report
        whole in `.<name>.old-*/report`: put it back before anything removes it."""
        if self.out.exists():
            return
        for entry in sorted(self.parent.glob(f".{glob.escape(self.out.name)}.old-*")):
            if (entry / "report").is_dir():
                os.rename(entry / "report", self.out)
                return

    def _remove_leftovers(self) -> None:
        """Staging folders of runs that were killed (the lock is ours, so none is in use)."""
        for entry in self.parent.iterdir():
            if entry.name.startswith((self._prefix, f".{self.out.name}.old-")) and entry.is_dir():
                shutil.rmtree(entry, ignore_errors=True)

    def publish(self) -> None:
        """Carry over what no run wrote, then swap the staging folder into `out` and remove the previous report."""
        staging = self.staging
        written = sorted(entry.name for entry in staging.iterdir())
        if self.out.is_dir():
            self._carry_over(staging, set(written))
        (staging / MANIFEST).write_text("".join(f"{name}\n" for name in written), encoding="utf-8")
        _fsync_folder(staging)
        if self.out.is_dir():
            if _exchange(staging, self.out):
                self.published = True  # the previous report is now at the staging path
                shutil.rmtree(staging, ignore_errors=True)
            else:
                previous = Path(tempfile.mkdtemp(prefix=f".{self.out.name}.old-", dir=self.parent))
                os.rename(self.out, previous / "report")
                os.rename(staging, self.out)
                self.published = True
                shutil.rmtree(previous, ignore_errors=True)
                shutil.rmtree(staging, ignore_errors=True)
        else:
            os.rename(staging, self.out)
            self.published = True
        _fsync_folder(self.parent)

    def _carry_over(self, staging: Path, written: set[str]) -> None:
        manifest = self.out / MANIFEST
        try:
            owned = set(manifest.read_text(encoding="utf-8").split("\n")) - {""}
        except OSError:  # an older report: the names runs write, and the stage pages
            owned = set(RUN_NAMES) | {f"{stage}.html" for stage in STAGES}
            owned |= {entry.name for entry in self.out.glob("*.html") if entry.name != "trade.html"}
        for entry in self.out.iterdir():
            if entry.name in owned or entry.name in written or entry.name == MANIFEST:
                continue
            target = staging / entry.name
            if entry.is_dir() and not entry.is_symlink():
                shutil.copytree(entry, target, symlinks=True, copy_function=_link_or_copy)
            else:
                _link_or_copy(str(entry), str(target))


def _link_or_copy(source: str, target: str) -> None:
    """A hard link where the file system allows one (cheap, and the old report keeps its own name for it)."""
    if os.path.islink(source):
        os.symlink(os.readlink(source), target)
        return
    try:
        os.link(source, target)
    except OSError:
        shutil.copy2(source, target)


def _exchange(first: Path, second: Path) -> bool:
    """Swap two folders atomically (Linux renameat2 RENAME_EXCHANGE); False where the system cannot."""
    name = ctypes.util.find_library("c")
    if name is None:
        return False
    libc = ctypes.CDLL(name, use_errno=True)
    renameat2 = getattr(libc, "renameat2", None)
    if renameat2 is None:
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    result = renameat2(_AT_FDCWD, os.fsencode(first), _AT_FDCWD, os.fsencode(second), _RENAME_EXCHANGE)
    if result == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):  # an old kernel or a file system without it
        return False
    raise OSError(code, f"cannot move the new report into {second}: {os.strerror(code)}")


def _fsync_folder(folder: Path) -> None:
    with contextlib.suppress(OSError):
        descriptor = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(descriptor)
        finally:
            os.close(descriptor)
