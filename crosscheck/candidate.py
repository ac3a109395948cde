"""An external program under test: `--candidate "CMD {scene} {out}"` draws a scene into a PPM or PNG file.

Candidates are students' programs, so nothing about them is trusted:

- the template is split into arguments (`shlex.split`) and each placeholder is substituted inside one argument,
  once; no shell ever sees the result, so a scene called `$(touch PWNED).toml` is only a file name;
- each candidate runs in its own session, and when it ends or runs out of time its whole process group is
  killed (SIGTERM, a short grace, SIGKILL): children it left behind do not outlive it;
- stdin is /dev/null; stdout and stderr are drained while it runs, each kept up to a cap (its head and its
  tail), decoded with errors="replace" and stripped of control characters, so they are safe in XML and HTML;
- `{out}` is read only if it is a regular file under a size cap, and its header is checked against the scene's
  size before any pixel is decoded (see `scenes.image_files`).

`run_candidate_contained` returns a `CandidateRun` or raises a `CandidateError`; both carry the captured output,
the exact argv and a shell-quoted command line that reruns the candidate alone. `run_candidate` is the old
interface that returns the Frame only.
"""

from __future__ import annotations

import contextlib
import ctypes
import json
import os
import re
import selectors
import shlex
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import numpy.typing as npt

from crosscheck.frame import Frame
from scenes.image_files import MAX_IMAGE_BYTES, WRONG_SIZE_PIXEL_BUDGET, ImageRefused, read_written_image
from scenes.model import Scene

PLACEHOLDERS = ("{scene}", "{out}", "{scene_json}")

DEFAULT_NAME = "candidate"
OUTPUT_KEPT_BYTES = 64 << 10
"""Of each of stdout and stderr, this many bytes are kept: the first half and the last half of the stream."""
KILL_GRACE_S = 0.25
"""Seconds between SIGTERM and SIGKILL to the candidate's process group."""
DRAIN_AFTER_KILL_S = 0.5
"""Seconds spent reading what is left in the pipes once the group is killed (a process that escaped the group
with setsid may hold them open forever)."""
OUT_NAME = "candidate.ppm"
"""The name `{out}` has in the candidate's private folder; a candidate may write PNG or PPM whatever it is called."""

ErrorKind = Literal["timeout", "exit-status", "signal", "no-image", "bad-image", "wrong-size", "not-started"]

_PLACEHOLDER = re.compile(r"\{([A-Za-z_][A-Za-z0-9_]*)\}")
_PLACEHOLDER_NAMES = tuple(placeholder.strip("{}") for placeholder in PLACEHOLDERS)
_SHELL_OPERATORS = frozenset({"|", "||", "&", "&&", ";", ";;", ">", ">>", "<", "<<", "2>", "2>&1", "&>", "|&"})
_UNSAFE_CHARACTERS = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f\ufffe\uffff]")
_NAME = re.compile(r"[A-Za-z0-9_.-]+")
_READ_CHUNK = 64 << 10


@dataclass(frozen=True)
class CandidateRun:
    """A candidate that exited 0 and wrote an image of the scene's size.

    frame: its image (colour only; timings["render"] is `elapsed`).
    elapsed: seconds from its start to the exit of its main process.
    stdout, stderr: what it printed, capped and made safe for XML/HTML (see `OUTPUT_KEPT_BYTES`).
    argv: the exact arguments it was started with (its `{out}` lies in a private folder, deleted since).
    rerun: a shell command line that runs it alone on the same scene (`shlex.join`), writing where the report
        can say; with `keep_dir` its `{out}` and `{scene_json}` are files there.
    name: the candidate's name (`NAME=` of its spec, "candidate" without one).
    """

    frame: Frame
    elapsed: float
    stdout: str
    stderr: str
    argv: tuple[str, ...]
    rerun: str
    name: str = DEFAULT_NAME


class CandidateError(RuntimeError):
    """The candidate failed, hung or wrote something unusable; the message says which.

    kind: "timeout", "exit-status", "signal", "no-image", "bad-image", "wrong-size" or "not-started".
    stdout, stderr, argv, rerun, name: as in `CandidateRun`.
    elapsed: seconds it ran (None if it never started).
    exit_status: its exit status when it exited by itself, else None.
    signal: the name of the signal that ended it when one did ("SIGSEGV"; "SIGTERM"/"SIGKILL" after a timeout).
    written: what it left at `{out}`, in words ("nothing written", "a FIFO", "a 10x8 PPM (P6, 257 bytes)").
    written_copy: a copy of that file in `keep_dir`, when one was given and the file was a readable regular one.
    written_pixels: uint8 [H, W, 3] of what it wrote when that decodes (an image of the wrong size, or a good
        image from a candidate that then failed), so the report can show it; else None.
    """

    def __init__(
        self,
        message: str,
        *,
        kind: ErrorKind = "exit-status",
        stdout: str = "",
        stderr: str = "",
        argv: tuple[str, ...] = (),
        rerun: str = "",
        name: str = DEFAULT_NAME,
        elapsed: float | None = None,
        exit_status: int | None = None,
        signal: str | None = None,
        written: str = "nothing written",
        written_copy: Path | None = None,
        written_pixels: npt.NDArray[np.uint8] | None = None,
    ) -> None:
        super().__init__(message)
        self.kind: ErrorKind = kind
        self.stdout = stdout
        self.stderr = stderr
        self.argv = argv
        self.rerun = rerun
        self.name = name
        self.elapsed = elapsed
        self.exit_status = exit_status
        self.signal = signal
        self.written = written
        self.written_copy = written_copy
        self.written_pixels = written_pixels


# --- templates and specs ------------------------------------------------------------------------------------


def parse_template(template: str) -> tuple[str, ...]:
    """The template's arguments, placeholders still in them; ValueError naming the template and the fix."""
    where = f"candidate command {template!r}"
    try:
        arguments = tuple(shlex.split(template))
    except ValueError as error:  # shlex says "No closing quotation" or "No escaped character"
        raise ValueError(f"{where}: {str(error).lower()}; balance its quotes") from None
    if not arguments:
        raise ValueError(f"{where}: empty; give a program and its arguments, e.g. './lab {{scene}} {{out}}'")
    for argument in arguments:
        if argument in _SHELL_OPERATORS:
            raise ValueError(
                f"{where}: {argument!r} is shell syntax, but the command runs without a shell; "
                "put the pipeline in a script, or use sh -c '...' _ {scene} {out}"
            )
        for match in _PLACEHOLDER.finditer(argument):
            if match.group(1) not in _PLACEHOLDER_NAMES:
                raise ValueError(
                    f"{where}: unknown placeholder {match.group()}; the placeholders are {', '.join(PLACEHOLDERS)}"
                )
    if not any("{out}" in argument for argument in arguments):
        raise ValueError(f"{where}: the command must contain {{out}}, the image it writes")
    _refuse_placeholders_in_shell_scripts(arguments, where)
    return arguments


_SHELLS = frozenset({"sh", "bash", "dash", "zsh", "ksh", "ash", "busybox"})


def _refuse_placeholders_in_shell_scripts(arguments: Sequence[str], where: str) -> None:
    """A placeholder inside the script of `sh -c '...'` is substituted into shell code: a scene file named
    `$(rm -rf ~).toml` would run. The script must take its files as arguments instead."""
    if os.path.basename(arguments[0]) not in _SHELLS:
        return
    for n, argument in enumerate(arguments[1:-1], start=1):
        if argument.startswith("-") and "c" in argument.lstrip("-") and _PLACEHOLDER.search(arguments[n + 1]):
            raise ValueError(
                f"{where}: a placeholder inside the shell script of {arguments[0]} {argument} would be run as "
                "shell code (a file name such as $(...).toml); pass the files as arguments: "
                'sh -c \'... "$1" "$2"\' _ {scene} {out}'
            )


def check_template(template: str) -> None:
    """ValueError if `template` cannot be run (see `parse_template`)."""
    parse_template(template)


def substitute(arguments: Sequence[str], values: Mapping[str, str]) -> tuple[str, ...]:
    """Each placeholder replaced inside its own argument, in one pass: a substituted value is never rescanned."""
    return tuple(_PLACEHOLDER.sub(lambda match: values[match.group(1)], argument) for argument in arguments)


def parse_candidate_spec(spec: str) -> tuple[str, str]:
    """`"alice=python3 alice.py {scene} {out}"` -> ("alice", the template); without `NAME=`, ("candidate", spec).

    The part before the first "=" is a name when it has no space, "/" or "{" (so `./lab --size=3 {out}` and
    `/opt/a=b/lab {out}` stay templates); a name is made of letters, digits, "_", "." and "-".
    """
    head, separator, template = spec.partition("=")
    if not separator or re.search(r"[\s/{]", head):
        check_template(spec)
        return DEFAULT_NAME, spec
    if not _NAME.fullmatch(head) or set(head) == {"."}:
        raise ValueError(f"candidate {spec!r}: the name {head!r} may use only letters, digits, '_', '.' and '-'")
    check_template(template)
    return head, template


def load_candidates_file(path: str | Path) -> list[tuple[str, str]]:
    """(name, template) for each `NAME=COMMAND` line of a text file; `#` starts a comment line, blank lines skip.

    Errors name the file and line: `class.txt:3: candidate command '...': unknown placeholder {scnee}; ...`.
    """
    path = Path(path)
    candidates: list[tuple[str, str]] = []
    first_line_of: dict[str, int] = {}
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        where = f"{path}:{number}"
        try:
            name, template = parse_candidate_spec(text)
        except ValueError as error:
            raise ValueError(f"{where}: {error}") from None
        if not text.startswith(f"{name}="):
            raise ValueError(f"{where}: expected NAME=COMMAND, e.g. alice=python3 alice.py {{scene}} {{out}}")
        if name in first_line_of:
            raise ValueError(f"{where}: the name {name!r} is already used on line {first_line_of[name]}")
        first_line_of[name] = number
        candidates.append((name, template))
    if not candidates:
        raise ValueError(f"{path}: no candidates; write one NAME=COMMAND per line")
    return candidates


# --- running one candidate ----------------------------------------------------------------------------------


def run_candidate(template: str, scene: Scene, timeout: float) -> Frame:
    """The candidate's image of `scene`, or CandidateError; the old interface of `run_candidate_contained`."""
    return run_candidate_contained(template, scene, timeout).frame


def run_candidate_contained(
    template: str,
    scene: Scene,
    timeout: float,
    *,
    deadline: float | None = None,
    name: str = DEFAULT_NAME,
    keep_dir: Path | None = None,
    output_kept_bytes: int = OUTPUT_KEPT_BYTES,
    max_image_bytes: int = MAX_IMAGE_BYTES,
    wrong_size_pixel_budget: int = WRONG_SIZE_PIXEL_BUDGET,
    kill_grace: float = KILL_GRACE_S,
) -> CandidateRun:
    """Run the candidate on `scene` in its own process group and read its image; CandidateError if it fails.

    timeout: seconds this candidate may take. deadline: a `time.monotonic()` instant the whole run must end by;
        the candidate gets min(timeout, what is left), and is not started once it has passed.
    keep_dir: where the rerun command's files go (`<key>.scene.json`, `<key>.rerun.ppm`) and, on failure, a copy
        of what the candidate wrote (`<key>.written.png|.ppm|.bin`), `<key>` being "<name>-<stage>-<scene>".
        Without it nothing is kept and the rerun command writes `<key>.ppm` in the current folder.
    """
    arguments = parse_template(template)
    if not timeout > 0:  # NaN included
        raise ValueError(f"candidate timeout must be a positive number of seconds, got {timeout!r}")
    key = _file_key(name, scene)
    with tempfile.TemporaryDirectory(prefix="crosscheck-candidate-", ignore_cleanup_errors=True) as private:
        out = Path(private) / OUT_NAME
        scene_json = Path(private) / "scene.json"
        resolved_json = json.dumps(scene.resolved(), indent=2)
        scene_json.write_text(resolved_json, encoding="utf-8")
        argv = substitute(arguments, _values(scene, out, scene_json))
        rerun = shlex.join(substitute(arguments, _rerun_values(scene, key, keep_dir, resolved_json, arguments)))
        context = _Context(argv, rerun, name, keep_dir, key, out, scene.size, max_image_bytes, wrong_size_pixel_budget)

        limit, limited_by = timeout, f"{timeout:.3g} s"
        if deadline is not None and deadline - time.monotonic() < timeout:
            limit = deadline - time.monotonic()
            limited_by = f"{max(limit, 0.0):.3g} s (the run's deadline)"
        if limit <= 0:
            raise context.error("timeout", "not started: the run's deadline had passed")
        try:
            finished = _run_contained(argv, limit, output_kept_bytes, kill_grace)
        except OSError as error:
            message = f"could not start {argv[0]!r}: {error.strerror or error} (it runs without a shell)"
            raise context.error("not-started", message) from None

        if finished.timed_out:
            raise context.error("timeout", f"timed out after {limited_by}", finished)
        if finished.returncode < 0:
            message = f"killed by signal {_signal_name(-finished.returncode)}{_tail(finished)}"
            raise context.error("signal", message, finished)
        if finished.returncode > 0:
            tail = _last_lines(finished.stderr or finished.stdout)
            raise context.error(
                "exit-status", f"exited with status {finished.returncode}: {tail or 'no output'}", finished
            )
        try:
            pixels, _ = context.read_image()
        except ImageRefused as refused:
            raise context.error(refused.kind, str(refused), finished, refused) from None
        return CandidateRun(
            frame=Frame(color=pixels, timings={"render": finished.elapsed}),
            elapsed=finished.elapsed,
            stdout=finished.stdout,
            stderr=finished.stderr,
            argv=argv,
            rerun=rerun,
            name=name,
        )


@dataclass(frozen=True)
class _Finished:
    """How the candidate's process ended, and what it printed."""

    returncode: int  # negative: the signal that ended it
    timed_out: bool
    elapsed: float
    stdout: str
    stderr: str


@dataclass(frozen=True)
class _Context:
    """One run of one candidate: what every CandidateError carries, and how its `{out}` is read."""

    argv: tuple[str, ...]
    rerun: str
    name: str
    keep_dir: Path | None
    key: str
    out: Path
    size: tuple[int, int]  # the scene's (width, height)
    max_image_bytes: int
    wrong_size_pixel_budget: int

    def read_image(self) -> tuple[npt.NDArray[np.uint8], bytes]:
        width, height = self.size
        return read_written_image(
            self.out,
            width,
            height,
            max_bytes=self.max_image_bytes,
            wrong_size_pixel_budget=self.wrong_size_pixel_budget,
        )

    def error(
        self, kind: ErrorKind, message: str, finished: _Finished | None = None, refused: ImageRefused | None = None
    ) -> CandidateError:
        """The error for this run; once the candidate has run, what it wrote is described (and kept) for the
        report, whether or not the failure is about the image."""
        written, data, pixels = "nothing written", None, None
        if refused is not None:
            written, data, pixels = refused.described, refused.data, refused.pixels
        elif finished is not None:
            try:
                pixels, data = self.read_image()
                written = f"an image of the scene's size ({len(data)} bytes)"
            except ImageRefused as unusable:
                written, data, pixels = unusable.described, unusable.data, unusable.pixels
        return CandidateError(
            message,
            kind=kind,
            stdout=finished.stdout if finished else "",
            stderr=finished.stderr if finished else "",
            argv=self.argv,
            rerun=self.rerun,
            name=self.name,
            elapsed=finished.elapsed if finished else None,
            exit_status=finished.returncode if finished and finished.returncode >= 0 else None,
            signal=_signal_name(-finished.returncode) if finished and finished.returncode < 0 else None,
            written=written,
            written_copy=self._keep(data),
            written_pixels=pixels,
        )

    def _keep(self, data: bytes | None) -> Path | None:
        """A copy of what the candidate wrote, in keep_dir, named after its format."""
        if self.keep_dir is None or data is None:
            return None
        suffix = ".png" if data.startswith(b"\x89PNG") else ".ppm" if data[:2] in (b"P3", b"P6") else ".bin"
        self.keep_dir.mkdir(parents=True, exist_ok=True)
        copy = self.keep_dir / f"{self.key}.written{suffix}"
        copy.write_bytes(data)
        return copy


def _values(scene: Scene, out: Path, scene_json: Path) -> dict[str, str]:
    return {
        "scene": str(scene.path.resolve()) if scene.path else str(scene_json),
        "out": str(out),
        "scene_json": str(scene_json),
    }


def _rerun_values(
    scene: Scene, key: str, keep_dir: Path | None, resolved_json: str, arguments: Sequence[str]
) -> dict[str, str]:
    """Paths for the rerun line: the scene file itself, and files in `keep_dir` that outlive the private folder."""
    folder = keep_dir.resolve() if keep_dir is not None else None
    kept_json = folder / f"{key}.scene.json" if folder is not None else Path(f"{key}.scene.json")
    needs_json = scene.path is None or any("{scene_json}" in argument for argument in arguments)
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)  # the rerun writes its image there
        if needs_json:
            kept_json.write_text(resolved_json, encoding="utf-8")
    out = folder / f"{key}.rerun.ppm" if folder is not None else Path(f"{key}.ppm")
    return {
        "scene": str(scene.path.resolve()) if scene.path else str(kept_json),
        "out": str(out),
        "scene_json": str(kept_json),
    }


def _file_key(name: str, scene: Scene) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", f"{name}-{scene.id}").strip("-.") or DEFAULT_NAME


# --- the contained process ----------------------------------------------------------------------------------


class _CappedCapture:
    """A stream's first and last bytes, up to `kept` in all; the middle is counted and dropped as it arrives."""

    def __init__(self, kept: int) -> None:
        self._head_cap = kept // 2
        self._tail_cap = kept - self._head_cap
        self._head = bytearray()
        self._tail = bytearray()
        self.total = 0

    def feed(self, chunk: bytes) -> None:
        self.total += len(chunk)
        room = self._head_cap - len(self._head)
        if room > 0:
            self._head += chunk[:room]
            chunk = chunk[room:]
        if chunk:
            self._tail += chunk
            if len(self._tail) > 2 * self._tail_cap:  # trimmed now and then, not per chunk: amortised O(1)
                del self._tail[: len(self._tail) - self._tail_cap]

    def text(self) -> str:
        tail = bytes(self._tail[-self._tail_cap :]) if self._tail_cap else b""
        dropped = self.total - len(self._head) - len(tail)
        head_text = _safe_text(bytes(self._head))
        if dropped <= 0:
            return head_text + _safe_text(tail)
        return f"{head_text}\n[… {dropped} bytes dropped]\n{_safe_text(tail)}"


def _safe_text(data: bytes) -> str:
    """UTF-8 with errors replaced, control characters (all but \\n and \\t) written as escapes: XML/HTML-safe."""
    text = data.decode("utf-8", errors="replace")
    return _UNSAFE_CHARACTERS.sub(
        lambda match: f"\\x{ord(match.group()):02x}" if ord(match.group()) < 256 else f"\\u{ord(match.group()):04x}",
        text,
    )


def _killed_with_runner() -> None:
    """In the candidate's process, before it starts: SIGKILL when the process running it dies (Linux's
    PR_SET_PDEATHSIG), so a killed run leaves no candidate behind."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(Exception):
            ctypes.CDLL(None).prctl(1, signal.SIGKILL, 0, 0, 0)


def _run_contained(argv: Sequence[str], limit: float, kept_bytes: int, grace: float) -> _Finished:
    """Run `argv` in a new session for at most `limit` seconds; its whole process group is dead on return."""
    started = time.monotonic()
    process = subprocess.Popen(
        argv, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True,
        preexec_fn=_killed_with_runner,
    )  # fmt: skip
    group = process.pid  # start_new_session: the child called setsid(), so its pid is its process group id
    assert process.stdout is not None and process.stderr is not None
    captures = {
        process.stdout.fileno(): _CappedCapture(kept_bytes),
        process.stderr.fileno(): _CappedCapture(kept_bytes),
    }
    exit_watch = _open_pidfd(process.pid)
    timed_out = False
    try:
        with selectors.DefaultSelector() as selector:
            for descriptor in captures:
                selector.register(descriptor, selectors.EVENT_READ)
            if exit_watch is not None:
                selector.register(exit_watch, selectors.EVENT_READ)
            end_at = started + limit
            while not _has_exited(process):
                remaining = end_at - time.monotonic()
                if remaining <= 0:
                    timed_out = True
                    break
                # Without a pidfd to wake on, its exit is polled every 10 ms.
                wait = remaining if exit_watch is not None else min(remaining, 0.01)
                for selected, _ in selector.select(wait):
                    if selected.fd != exit_watch:
                        _read_into(selector, selected.fd, captures[selected.fd])
            elapsed = time.monotonic() - started
            _kill_group(group, process, grace)
            drain_until = time.monotonic() + DRAIN_AFTER_KILL_S
            while len(selector.get_map()) > (1 if exit_watch is not None else 0):
                remaining = drain_until - time.monotonic()
                if remaining <= 0:
                    break
                for selected, _ in selector.select(remaining):
                    if selected.fd != exit_watch:
                        _read_into(selector, selected.fd, captures[selected.fd])
    finally:
        if process.returncode is None:  # an exception (KeyboardInterrupt too) left it running
            _kill_group(group, process, grace)
        if exit_watch is not None:
            os.close(exit_watch)
        process.stdout.close()
        process.stderr.close()
    assert process.returncode is not None
    stdout, stderr = (capture.text() for capture in captures.values())
    return _Finished(process.returncode, timed_out, elapsed, stdout, stderr)


def _read_into(selector: selectors.BaseSelector, descriptor: int, capture: _CappedCapture) -> None:
    chunk = os.read(descriptor, _READ_CHUNK)
    if chunk:
        capture.feed(chunk)
    else:  # end of file: every writer has closed its end
        selector.unregister(descriptor)


def _open_pidfd(pid: int) -> int | None:
    """A descriptor that becomes readable when `pid` exits (Linux 5.3+), or None where there is none."""
    try:
        return os.pidfd_open(pid)
    except (AttributeError, OSError):
        return None


def _has_exited(process: subprocess.Popen[bytes]) -> bool:
    """Whether the main process has exited, without reaping it: while it is a zombie its pid, and so its process
    group id, cannot be reused, so killing the group later cannot hit a stranger."""
    try:
        return os.waitid(os.P_PID, process.pid, os.WEXITED | os.WNOHANG | os.WNOWAIT) is not None
    except (AttributeError, ChildProcessError):
        return process.poll() is not None


def _kill_group(group: int, process: subprocess.Popen[bytes], grace: float) -> None:
    """SIGTERM to the whole group, `grace` seconds for it to go, then SIGKILL; the main process reaped.

    "The group" includes any process of the candidate's session that moved to a group of its own (setpgid):
    only setsid leaves the session, and a process that does so cannot be found without cgroups.
    """
    _signal_group(group, signal.SIGTERM)
    give_up_at = time.monotonic() + grace
    with contextlib.suppress(subprocess.TimeoutExpired):
        process.wait(timeout=grace)
    while _group_alive(group) and time.monotonic() < give_up_at:
        time.sleep(0.01)
    if _group_alive(group) or process.returncode is None:
        _signal_group(group, signal.SIGKILL)
        process.wait()
        give_up_at = time.monotonic() + 1.0  # SIGKILL cannot be caught: the kernel only needs a moment
        while _group_alive(group) and time.monotonic() < give_up_at:
            time.sleep(0.01)


def _signal_group(group: int, signal_number: signal.Signals) -> None:
    # Gone already; or a member that may not be signalled (setuid).
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(group, signal_number)
    for pid in _live_members(group) or ():
        _signal_session_member(pid, group, signal_number)


def _signal_session_member(pid: int, session: int, signal_number: signal.Signals) -> None:
    """Signal `pid` if it still is in `session`: through a pidfd where there is one, so a pid reused between the
    scan of /proc and the signal cannot be hit."""
    if not hasattr(signal, "pidfd_send_signal"):
        return  # killpg reached its group; a member that left the group stays out of reach here
    try:
        pidfd = os.pidfd_open(pid)
    except OSError:  # it is gone
        return
    try:
        if _stat_fields(pid)[3:4] == [str(session)]:
            signal.pidfd_send_signal(pidfd, signal_number)
    except (ProcessLookupError, PermissionError, IndexError):
        pass
    finally:
        os.close(pidfd)


def _group_alive(group: int) -> bool:
    """Whether a process of the group (or of its session) still runs. Zombies do not count: once its parent is
    gone a zombie waits for init to reap it, some container inits never do, and it can no longer do anything."""
    members = _live_members(group)
    if members is not None:
        return bool(members)
    try:
        os.killpg(group, 0)
    except ProcessLookupError:
        return False
    return True


def _live_members(group: int) -> list[int] | None:
    """The pids, from /proc, of the processes in `group` or in the session it leads that are not zombies; None
    where there is no /proc."""
    try:
        pids = [int(name) for name in os.listdir("/proc") if name.isdigit()]
    except OSError:
        return None
    wanted = str(group)
    members = []
    for pid in pids:
        fields = _stat_fields(pid)  # state, ppid, pgrp, session, ...
        if len(fields) >= 4 and (fields[2] == wanted or fields[3] == wanted) and fields[0] not in ("Z", "X"):
            members.append(pid)
    return members


def _stat_fields(pid: int) -> list[str]:
    """The fields of /proc/PID/stat after "pid (comm)", or [] if it is gone."""
    try:
        descriptor = os.open(f"/proc/{pid}/stat", os.O_RDONLY)
    except OSError:  # it exited while /proc was listed
        return []
    try:
        line = os.read(descriptor, 4096)
    except OSError:
        return []
    finally:
        os.close(descriptor)
    # comm may hold spaces and parentheses, so the fields start after the last ")".
    return line[line.rfind(b")") + 2 :].decode("ascii", errors="replace").split()


def _signal_name(number: int) -> str:
    try:
        return signal.Signals(number).name
    except ValueError:
        return str(number)


def _last_lines(text: str, count: int = 3, max_chars: int = 500) -> str:
    """The last lines of what it printed, on one line, for the one-line message."""
    lines = [line.strip() for line in text.strip().splitlines() if line.strip()][-count:]
    joined = " | ".join(lines)
    return joined if len(joined) <= max_chars else "…" + joined[-max_chars:]


def _tail(finished: _Finished) -> str:
    tail = _last_lines(finished.stderr or finished.stdout)
    return f": {tail}" if tail else ""
