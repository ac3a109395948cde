"""`python -m crosscheck.zoo NAME SCENE OUT`: draw SCENE (a scene file or the resolved JSON) with the zoo's
candidate NAME into OUT (PNG, or the lab's PPM for a .ppm name). `--list` lists the candidates.

Exit status: 0 when the image was written, 2 on a bad name or scene (the message on stderr)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence


def main(argv: Sequence[str] | None = None) -> int:
    from crosscheck.zoo import ZOO

    parser = argparse.ArgumentParser(prog="python -m crosscheck.zoo", description=__doc__.splitlines()[0])
    parser.add_argument("--list", action="store_true", help="list the candidates and exit")
    parser.add_argument("name", nargs="?", help="the candidate (see --list)")
    parser.add_argument(
        "scene", nargs="?", help="the scene: a TOML scene file ({scene}) or resolved JSON ({scene_json})"
    )
    parser.add_argument("out", nargs="?", help="the image to write (PNG, or PPM for a .ppm name)")
    args = parser.parse_args(argv)
    if args.list:
        for entry in ZOO.values():
            kind = "correct" if entry.correct else entry.bug
            print(f"{entry.name:32} {kind:48} {','.join(entry.stages) or '-'}")
            print(f"{'':32} {entry.description}")
        return 0
    if args.name is None or args.scene is None or args.out is None:
        parser.print_usage(sys.stderr)
        print("expected NAME SCENE OUT (or --list)", file=sys.stderr)
        return 2
    if args.name not in ZOO:
        print(f"unknown zoo candidate {args.name!r}; expected one of {', '.join(ZOO)}", file=sys.stderr)
        return 2
    entry = ZOO[args.name]

    from cpu_renderer.io import save_image
    from crosscheck.zoo.scene_json import load_candidate_scene
    from scenes.loader import SceneError

    try:
        scene = load_candidate_scene(args.scene)
    except (SceneError, OSError, KeyError, TypeError, ValueError) as error:
        print(f"{args.scene}: cannot read the scene: {error}", file=sys.stderr)
        return 2
    save_image(entry.draw(scene), args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
