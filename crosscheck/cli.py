"""`crosscheck`: run the cross-check and write the report, render one scene, list the scene library."""

from __future__ import annotations

import argparse
import glob
import os
import signal
import sys
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from crosscheck import interrupts
from crosscheck.interrupts import Interrupted
from crosscheck.knobs import KNOBS, MODES, RenderKnobs
from crosscheck.report_folder import ReportFolder, ReportFolderError
from reference.context import PLATFORMS, GLUnavailableError
from scenes.loader import SceneError, library_paths, load_scene, scene_ids
from scenes.model import STAGES

EXIT_PASS, EXIT_FAIL, EXIT_BAD_INPUT = 0, 1, 2
DEFAULT_OUT = Path("reports/out")

console = Console(stderr=True)


class UsageError(Exception):
    """Bad input from the command line: exit code 2 with one message."""


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="crosscheck", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="cross-check scenes against OpenGL and write the report")
    run.add_argument("--stage", action="append", default=[], choices=STAGES, help="only this stage (repeatable)")
    run.add_argument("--scene", action="extend", nargs="+", default=[], type=Path, help="scene files (repeatable)")
    run.add_argument(
        "--reference", action="append", choices=("lab", "moderngl", "pyrender", "all"),
        help="reference(s) to judge against (repeatable; default all: moderngl and pyrender, and for a candidate "
        "also the lab, this project's renderer in the lab's mode, judged by the lab's rules)",
    )  # fmt: skip
    run.add_argument("--platform", choices=PLATFORMS, default="egl", help="headless GL platform (default egl)")
    run.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"report folder (default {DEFAULT_OUT})")
    run.add_argument("--junit", type=Path, help="also write JUnit XML here")
    run.add_argument(
        "--shard", metavar="K/N", help="only shard K of N (a split balanced by cost, stable as scenes are added)"
    )
    run.add_argument(
        "--shard-costs", type=Path, metavar="RESULTS", help="split by the scene times of a previous results.json"
    )
    run.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="parallel processes (default: cores)")
    _add_threads(run)
    run.add_argument(
        "--candidate", action="append", default=[],
        help='an external renderer under test: "CMD {scene} {out}" ({scene_json} too); "NAME=CMD ..." names it; '
        "repeat it to judge a class of renderers in one run",
    )  # fmt: skip
    run.add_argument(
        "--candidates", type=Path, help="a file of candidates, one NAME=COMMAND per line (# comments), judged together"
    )
    run.add_argument("--candidate-timeout", type=float, default=60.0, help="seconds per scene (default 60)")
    run.add_argument(
        "--time-limit", type=float, help="seconds for all candidates' runs together; once spent, none is started"
    )
    _add_knobs(run)

    render = sub.add_parser(
        "render", help="draw one scene (or, as the lab's main does, one OFF mesh) into an image file"
    )
    render.add_argument("scene", type=Path, help="a scene .toml, or an .off mesh drawn as the lab's main draws it")
    render.add_argument("-o", "--output", type=Path, required=True, help="OUT.png or OUT.ppm")
    render.add_argument("--renderer", choices=("cpu", "moderngl", "pyrender"), default="cpu")
    render.add_argument("--platform", choices=PLATFORMS, default="egl")
    _add_threads(render)
    _add_knobs(render)

    bench = sub.add_parser("bench", help="time every combination of knobs and its distance to GL: the trade page")
    bench.add_argument("--stage", action="append", default=[], choices=STAGES, help="only this stage (repeatable)")
    bench.add_argument("--scene", action="extend", nargs="+", default=[], type=Path, help="scene files")
    bench.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"report folder (default {DEFAULT_OUT})")
    bench.add_argument("--platform", choices=PLATFORMS, default="egl")
    bench.add_argument("--repeats", type=int, default=5, help="timed runs per measurement, after a warm-up")
    bench.add_argument(
        "--sizes", type=int, nargs="*", default=[1_000, 10_000, 100_000, 500_000],
        help="triangle counts of the cost curve (1000 10000 100000 500000; none to skip)",
    )  # fmt: skip
    _add_knobs(bench, default_mode=None)

    selftest = sub.add_parser(
        "selftest", help="run the bug zoo through the judge: every bug caught and diagnosed, every correct one passes"
    )
    selftest.add_argument("--entry", action="append", default=None, help="only this zoo renderer (repeatable)")
    selftest.add_argument("--scenes-per-stage", type=int, default=2, help="library scenes per stage (default 2)")
    selftest.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="parallel processes")
    selftest.add_argument("--platform", choices=PLATFORMS, default="egl")
    selftest.add_argument("--out", type=Path, help="also write selftest.json here")

    merge = sub.add_parser("merge", help="one report from the reports of a run's shards (run --shard K/N)")
    merge.add_argument("shards", nargs="+", type=Path, help="the shards' report folders, all N of them")
    merge.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"report folder (default {DEFAULT_OUT})")
    merge.add_argument("--junit", type=Path, help="also write JUnit XML here")
    merge.add_argument(
        "--force", action="store_true", help="merge shards of different commits, knobs, modes, candidates or drivers"
    )
    diff = sub.add_parser("diff", help="what changed between two runs' reports (exit 1 when a verdict regressed)")
    diff.add_argument("old", type=Path, help="the earlier run's report folder")
    diff.add_argument("new", type=Path, help="the later run's report folder")
    diff.add_argument("--out", type=Path, help="also write the page of changed scenes, diff.html, into this folder")

    scenes = sub.add_parser("scenes", help="list the built-in scene library")
    scenes.add_argument("--stage", action="append", default=[], choices=STAGES)
    return parser


def _add_threads(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--threads", type=int, default=None,
        help="threads of the CPU renderer per draw (0: every core; the same pictures for any number); default: "
        "every core, shared among the --jobs workers of a run",
    )  # fmt: skip


def _checked_threads(threads: int | None, jobs: int = 1) -> int:
    """--threads as given, or by default the machine's cores shared among `jobs` workers (at least one each)."""
    if threads is None:
        return max(1, (os.cpu_count() or 1) // max(1, jobs))
    if threads < 0:
        raise UsageError(f"--threads must be 0 (every core) or positive, got {threads}")
    return threads


def _add_knobs(parser: argparse.ArgumentParser, default_mode: str | None = "lab") -> None:
    parser.add_argument(
        "--mode", choices=tuple(MODES), default=default_mode,
        help="a preset of the knobs: lab (the lab's choices, default), fast, or gl-exact (llvmpipe's coverage)"
        + ("" if default_mode else "; bench: only that preset"),
    )  # fmt: skip
    for knob in KNOBS:
        choices = tuple(v for v in knob.values if v is not None)
        parser.add_argument(knob.option, type=type(choices[0]), choices=choices, help=knob.help)


def _knobs(args: argparse.Namespace) -> RenderKnobs:
    """The preset (lab by default), with every knob given on the command line in its place."""
    base = MODES[args.mode or "lab"]
    given = {knob.name: getattr(args, knob.name) for knob in KNOBS if getattr(args, knob.name) is not None}
    return replace(base, **given)


def _scene_paths(stages: list[str], files: list[Path], *, validate: bool = True) -> tuple[Path, ...]:
    """The scene files chosen; with `validate` every one must load (the bench and the scene list), otherwise only
    exist: a run judges a scene that does not load as that scene's error verdict, and goes on."""
    paths = list(files)
    if stages or not files:
        paths += library_paths(stages)
    for path in paths:
        if validate:
            load_scene(path)  # validate everything before drawing anything
        elif not path.exists():
            raise UsageError(f"{path}: no such scene file")
    if not paths:
        raise UsageError("no scenes to cross-check")
    return tuple(dict.fromkeys(p.resolve() for p in paths))


def _stage_of(path: Path) -> str:
    """A scene's stage, or for one that does not load the folder it lies in (its verdict will be the error)."""
    try:
        return load_scene(path).stage
    except SceneError:
        return path.parent.name


def command_run(args: argparse.Namespace) -> int:
    from crosscheck.renderers import CANDIDATE_REFERENCES, REFERENCES
    from crosscheck.results import SceneResult
    from crosscheck.run import RunOptions, run
    from reports.html import write_report
    from reports.junit import write_junit

    if args.jobs < 1:
        raise UsageError(f"--jobs must be at least 1, got {args.jobs}")
    for option, value in (("--candidate-timeout", args.candidate_timeout), ("--time-limit", args.time_limit)):
        if value is not None and not value > 0:
            raise UsageError(f"{option} must be a positive number of seconds, got {value}")
    candidates = _candidates(args.candidate, args.candidates)
    os.environ["PYOPENGL_PLATFORM"] = args.platform
    chosen = args.reference or ["all"]
    everything = CANDIDATE_REFERENCES if candidates else REFERENCES
    references = everything if "all" in chosen else tuple(dict.fromkeys(chosen))
    paths = _scene_paths(args.stage, args.scene, validate=False)
    ids = tuple(scene_ids(paths, [_stage_of(p) for p in paths]))
    shard = None
    if args.shard is not None:  # ids come from the whole selection, so that every shard names a scene alike
        from crosscheck.shard import parse_shard, select

        paths, ids, shard = select(paths, ids, parse_shard(args.shard), args.shard_costs)
    out = args.out.resolve()
    junit_inside = args.junit is not None and args.junit.resolve().is_relative_to(out)
    if junit_inside:
        _check_junit_inside(args.junit.resolve(), out)
    with ReportFolder(out) as folder, ThreadPoolExecutor(1) as hashing:
        options = RunOptions(
            scene_paths=paths,
            out_dir=folder.staging,
            references=references,
            platform=args.platform,
            jobs=min(args.jobs, len(paths)),
            candidates=candidates,
            candidate_timeout=args.candidate_timeout,
            deadline=None if args.time_limit is None else time.monotonic() + args.time_limit,
            knobs=_knobs(args),
            scene_ids=ids,
            threads=_checked_threads(args.threads, min(args.jobs, len(paths))),
        )
        # The scenes' inputs are hashed (textures decoded) in this process while the workers draw: it idles.
        from crosscheck.provenance import collect, scenes_inputs

        inputs = hashing.submit(scenes_inputs, paths, ids)
        started = time.perf_counter()
        with Progress(
            TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
            console=console, transient=True,
        ) as progress:  # fmt: skip
            task = progress.add_task("cross-checking", total=len(paths))

            def advance(scene_results: list[SceneResult]) -> None:
                progress.update(task, advance=1, description=scene_results[0].id if scene_results else "")

            # Paths the candidate's rerun lines name are the report's, once it is in place.
            results = [_relocated(r.to_json(), folder.staging, out) for r in run(options, on_result=advance)]
        seconds = time.perf_counter() - started
        meta = {
            "references": list(references),
            "candidate": " · ".join(name for name, _ in candidates) or "cpu_renderer",
            "candidates": [{"name": name, "command": template} for name, template in candidates],
            "platform": args.platform,
            "run_seconds": seconds,
            "jobs": options.jobs,
            "knobs": options.knobs.as_dict(),
            "mode": args.mode,
        }
        meta["provenance"] = collect(paths, ids, results, knobs=meta["knobs"], mode=args.mode, scenes=inputs.result())
        if shard is not None:
            meta["shard"] = shard
        try:
            write_report(results, folder.staging, meta)
            if junit_inside:  # part of the report, swapped in with it
                junit = folder.staging / args.junit.resolve().relative_to(out)
                write_junit(results, junit, report_dir=out, meta=meta)
            interrupts.check()  # a signal whose exception was swallowed on the way: the report is not replaced
            folder.publish()
        except OSError as error:  # a full disk says which folder, and that the previous report is as it was
            raise OSError(
                error.errno, f"cannot write the report {out} ({error.strerror or error}); the previous one is as it was"
            ) from error
    if args.junit is not None and not junit_inside:
        _write_atomically(args.junit, lambda path: write_junit(results, path, report_dir=out, meta=meta))
    _print_summary(results, references, seconds, out / "index.html")
    return exit_code(results)


def _candidates(given: list[str], listed: Path | None) -> tuple[tuple[str, str], ...]:
    """(name, template) of every candidate from --candidate (repeatable) and --candidates FILE; names unique."""
    from crosscheck.candidate import load_candidates_file, parse_candidate_spec

    try:
        specs = [parse_candidate_spec(spec) for spec in given]
        if listed is not None:
            specs += load_candidates_file(listed)
    except ValueError as error:
        raise UsageError(str(error)) from error
    except OSError as error:
        raise UsageError(f"--candidates {listed}: cannot read ({error.strerror})") from error
    seen: set[str] = set()
    for name, _ in specs:
        if name in seen:
            raise UsageError(
                f"two candidates are named {name!r}: name each one, --candidate NAME=COMMAND"
                if len(specs) > 1 else f"candidate {name!r} given twice"
            )  # fmt: skip
        seen.add(name)
    return tuple(specs)


def _check_junit_inside(junit: Path, out: Path) -> None:
    """A JUnit file inside the report folder: a file of its own at the top, not one of the report's."""
    from crosscheck.report_folder import MANIFEST, RUN_NAMES

    relative = junit.relative_to(out)
    reserved = (RUN_NAMES - {"junit.xml"}) | {MANIFEST, "trade.html", "bench.json", "diff.html", "diff.json"}
    if len(relative.parts) != 1 or relative.suffix.lower() != ".xml" or relative.name in reserved:
        raise UsageError(
            f"--junit {junit}: inside --out it must be an .xml file at the report's top (e.g. {out / 'junit.xml'}), "
            "not one of the report's own files"
        )


def _relocated(value: Any, staging: Path, out: Path) -> Any:
    """`value` with every string naming the staging folder naming `out` instead."""
    if isinstance(value, str):
        return value.replace(str(staging), str(out))
    if isinstance(value, dict):
        return {k: _relocated(v, staging, out) for k, v in value.items()}
    if isinstance(value, list):
        return [_relocated(v, staging, out) for v in value]
    return value


def _write_atomically(path: Path, write: Callable[[Path], None]) -> None:
    """Write through a temporary file beside `path`, renamed over it once complete; a path that is not a regular
    file (/dev/null, a FIFO, a device) is written in place, never replaced."""
    path = path.resolve()
    if path.is_dir():
        raise UsageError(f"--junit {path}: is a folder; give a file name")
    if path.exists() and not path.is_file():
        write(path)
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    for stale in path.parent.glob(f".{glob.escape(path.name)}.tmp-*"):  # a killed run's
        stale.unlink(missing_ok=True)
    temporary = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        write(temporary)
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)


def exit_code(results: list[dict[str, Any]]) -> int:
    """0: every verdict passed; 1: some verdict failed; 2: some scene or reference could not be judged (it does
    not load, a reference raised or is broken), whatever else failed."""
    if any(r["status"] == "error" for r in results):
        return EXIT_BAD_INPUT
    return EXIT_PASS if all(r["passed"] for r in results) else EXIT_FAIL


def _print_summary(results: list[dict[str, Any]], references: tuple[str, ...], seconds: float, index: Path) -> None:
    table = Table(title="cross-check")
    table.add_column("stage")
    table.add_column("scenes", justify="right")
    table.add_column("passed", justify="right", style="green")
    table.add_column("failed", justify="right")
    for ref in references:
        table.add_column(f"px ≠ {ref}", justify="right")
    for stage in dict.fromkeys(r["stage"] for r in results):
        rows = [r for r in results if r["stage"] == stage]
        failed = sum(1 for r in rows if not r["passed"])
        cells = [stage, str(len(rows)), str(len(rows) - failed), f"[red]{failed}[/red]" if failed else "0"]
        for ref in references:
            drawn = [r["references"][ref] for r in rows if "differing_pixels" in r["references"].get(ref, {})]
            cells.append(str(sum(o["differing_pixels"] for o in drawn)) if drawn else "—")
        table.add_row(*cells)
    console.print(table)
    for r in results:
        if r.get("error"):
            console.print(f"[red]ERROR[/red] {r['id']}: {r['error']}", highlight=False, soft_wrap=True)
        if not r["passed"]:
            for ref, o in r["references"].items():
                if not o.get("passed"):
                    word = "ERROR" if o.get("status") == "error" else "FAIL"
                    console.print(
                        f"[red]{word}[/red] {r['id']} vs {ref}: {o.get('verdict')}", highlight=False, soft_wrap=True
                    )
    console.print(f"report: {index}  ({seconds:.1f} s)")


def command_render(args: argparse.Namespace) -> int:
    from cpu_renderer.io import save_image

    if args.scene.suffix.lower() == ".off":
        from scenes.lab_main import lab_main_scene

        scene = lab_main_scene(args.scene)
    else:
        scene = load_scene(args.scene)
    if args.output.suffix.lower() not in (".png", ".ppm"):
        raise UsageError(f"{args.output}: the output must end in .png or .ppm")
    from crosscheck.renderers import RendererConfig, create_renderer

    os.environ["PYOPENGL_PLATFORM"] = args.platform  # before pyrender imports PyOpenGL
    renderer = create_renderer(args.renderer, RendererConfig(args.platform, threads=_checked_threads(args.threads)))
    try:
        frame = renderer.render(scene, knobs=_knobs(args))
    finally:
        renderer.release()
    save_image(frame.color, args.output)
    console.print(f"{scene.id}: {args.renderer} → {args.output}")
    return EXIT_PASS


def command_bench(args: argparse.Namespace) -> int:
    from crosscheck.bench import COST_SIZES, anchor_threads, bench_tables, run_bench
    from reports.trade import write_trade_page

    if args.repeats < 1:
        raise UsageError(f"--repeats must be at least 1, got {args.repeats}")
    for size in args.sizes:
        if size not in COST_SIZES:
            raise UsageError(f"--sizes: {size} is not one of {', '.join(map(str, COST_SIZES))}")
    os.environ["PYOPENGL_PLATFORM"] = args.platform
    paths = list(_scene_paths(args.stage, args.scene))
    combinations = _bench_combinations(args)
    started = time.perf_counter()
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  console=console, transient=True) as progress:  # fmt: skip
        # The scenes, then the anchor: the CPU modes and the GL path, and llvmpipe's resident draw per thread count.
        task = progress.add_task("benchmarking", total=len(paths) + 1 + len(anchor_threads()))
        bench = run_bench(
            paths, args.platform, args.repeats, tuple(args.sizes), combinations,
            on_scene=lambda name: progress.update(task, advance=1, description=name),
        )  # fmt: skip
    page = write_trade_page(bench, args.out.resolve())
    for table in bench_tables(bench):
        Console().print(table)
    console.print(f"trade page: {page}  ({time.perf_counter() - started:.1f} s)")
    return EXIT_PASS


def _bench_combinations(args: argparse.Namespace) -> tuple[RenderKnobs, ...]:
    """Every combination, or the preset given, or those matching every knob given."""
    from crosscheck.bench import COMBINATIONS

    if args.mode is not None:
        return (_knobs(args),)
    wanted = {knob.name: getattr(args, knob.name) for knob in KNOBS if getattr(args, knob.name) is not None}
    chosen = tuple(k for k in COMBINATIONS if all(getattr(k, n) == v for n, v in wanted.items()))
    if not chosen:
        # A combination the table does not hold: measure it alone.
        return (_knobs(args),)
    return chosen


def command_selftest(args: argparse.Namespace) -> int:
    from crosscheck.selftest import command_selftest as run_selftest
    from crosscheck.zoo import ZOO

    for name in args.entry or []:
        if name not in ZOO:
            raise UsageError(f"--entry {name!r}: not a zoo renderer; expected one of {', '.join(ZOO)}")
    if args.scenes_per_stage < 1:
        raise UsageError(f"--scenes-per-stage must be at least 1, got {args.scenes_per_stage}")
    os.environ["PYOPENGL_PLATFORM"] = args.platform
    return run_selftest(args.entry, args.scenes_per_stage, args.jobs, args.platform, args.out)


def command_scenes(args: argparse.Namespace) -> int:
    table = Table(title="scene library")
    for column in ("stage", "scene", "size", "primitives", "name"):
        table.add_column(column)
    for path in library_paths(args.stage):
        scene = load_scene(path)
        table.add_row(scene.stage, path.stem, f"{scene.width}×{scene.height}", str(scene.primitive_count), scene.name)
    Console().print(table)
    return EXIT_PASS


def command_merge(args: argparse.Namespace) -> int:
    from crosscheck.merge import merge_reports

    results, _ = merge_reports(args.shards, args.out, force=args.force, junit=args.junit)
    console.print(f"merged {len(args.shards)} shards, {len(results)} results: {args.out.resolve() / 'index.html'}")
    return exit_code(results)


def command_diff(args: argparse.Namespace) -> int:
    from crosscheck.diff import compare_runs, print_diff, read_run
    from reports.diff_page import write_diff_page

    diff = compare_runs(read_run(args.old, "OLD"), read_run(args.new, "NEW"))
    print_diff(diff, Console())
    if args.out is not None:
        console.print(f"page: {write_diff_page(diff, args.out.resolve())}")
    return EXIT_FAIL if diff.regressed else EXIT_PASS


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    commands = {
        "run": command_run, "render": command_render, "bench": command_bench, "scenes": command_scenes,
        "selftest": command_selftest, "merge": command_merge, "diff": command_diff,
    }  # fmt: skip
    with interrupts.handled():
        try:
            # A bad CPU_RENDERER_SIMD is the environment's error, named once (every image would refuse it).
            from cpu_renderer._core import default_simd_level

            default_simd_level()
            return commands[args.command](args)
        except Interrupted as error:
            return _interrupted(error)
        except KeyboardInterrupt:
            return _interrupted(Interrupted(signal.SIGINT))
        except Exception as error:
            # A signal some library swallowed (an import interrupted half-way) shows as a later error: the
            # interrupt is what happened.
            pending = interrupts.pending()
            if pending is not None:
                return _interrupted(pending)
            return _failed(error)


def _interrupted(error: Interrupted) -> int:
    console.print(f"[red]interrupted[/red] ({error}): the previous report, if any, is as it was", highlight=False)
    return error.exit_code


def _failed(error: Exception) -> int:
    """Exit 2 with one line: bad input names its file and field; a bug of crosscheck says so (never exit 1, the
    code of a failed verdict), the traceback on demand."""
    if isinstance(error, (SceneError, UsageError, GLUnavailableError, ReportFolderError, ValueError, OSError)):
        console.print(f"[red]error:[/red] {error}", highlight=False, soft_wrap=True)
    elif isinstance(error, (MemoryError, RecursionError, OverflowError)):
        console.print(
            f"[red]error:[/red] {type(error).__name__}: {error} (an input beyond this tool's budget)", soft_wrap=True
        )
    else:
        if os.environ.get("CROSSCHECK_TRACEBACK"):
            raise error
        console.print(
            f"[red]internal error:[/red] {type(error).__name__}: {error} (CROSSCHECK_TRACEBACK=1 shows where)",
            highlight=False,
            soft_wrap=True,
        )
    return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
