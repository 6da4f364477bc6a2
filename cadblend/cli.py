"""The ``cadblend`` command.

cadblend gallery [--only NAME ...] [--out DIR] [--no-render] [FOLDER]
cadblend version
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="cadblend", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    g = sub.add_parser("gallery", help="build, validate, export and picture every gallery model")
    g.add_argument("folder", nargs="?", help="gallery folder (default: ./gallery)")
    g.add_argument("--only", nargs="+", metavar="NAME", help="run only these models")
    g.add_argument("--out", help="output folder (default: <gallery>/out)")
    g.add_argument("--no-render", action="store_true", help="skip the PNG pictures")
    sub.add_parser("version", help="print the version and the OCP in use")
    args = parser.parse_args(argv)

    if args.command == "version":
        from . import __version__
        from .errors import MissingDependencyError

        try:
            from .occ.compat import OCP_VERSION as ocp
        except MissingDependencyError:
            ocp = "not installed"
        print(f"cadblend {__version__} (OCP {ocp}, Python {sys.version.split()[0]})")
        return 0

    from .errors import CadblendError
    from .gallery_runner import format_table, run_gallery

    try:
        results = run_gallery(args.folder, args.out, args.only, render=not args.no_render)
    except CadblendError as exc:
        print(f"cadblend gallery: {exc}", file=sys.stderr)
        return 2
    print(format_table(results))
    return 0 if all(r.ok for r in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
