"""The ``celtic`` command line.

``celtic render`` draws a design to SVG or PNG, ``celtic info`` describes its
knot and ``celtic evolve`` runs an evolution job without the server. A design
comes from a JSON file (``-`` for standard input), from
``--grid``/``--break`` options, or both (options override the file). Bad input
ends with one line on standard error naming the problem and exit status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from pydantic import ValidationError

from engine.errors import CelticError
from engine.limits import MAX_PNG_SIDE
from schemas.design import DesignGenotype
from schemas.errors import error_line, error_message
from service.cli.evolve import add_evolve_parser, evolve

__all__ = ["main"]



class UsageError(Exception):
    """Bad command-line input: reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, not argparse's usage block
        raise UsageError(message)


def _grid_size(text: str) -> tuple[int, int]:
    try:
        p, q = text.lower().split("x")
        return int(p), int(q)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--grid wants PxQ such as 6x4, got {text!r}") from None


def _break(text: str) -> dict[str, Any]:
    parts = text.split(",")
    try:
        if len(parts) not in (2, 3):
            raise ValueError
        brk: dict[str, Any] = {"at": [int(parts[0]), int(parts[1])]}
    except ValueError:
        raise argparse.ArgumentTypeError(f"--break wants X,Y or X,Y,h|v, got {text!r}") from None
    if len(parts) == 3:
        brk["mirror"] = parts[2]
    return brk


def _add_design_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("design", nargs="?", help="design JSON file ({grid, style}); - reads stdin")
    p.add_argument("--grid", type=_grid_size, metavar="PxQ", help="grid of P columns, Q rows")
    p.add_argument("--break", dest="breaks", type=_break, action="append", default=[],
                   metavar="X,Y[,h|v]", help="a break at site (X, Y) (repeatable)")
    p.add_argument("--flip", action="store_true", help="mirror image of the over/under phase")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="celtic", description="Celtic Canvas: knotwork from grids with breaks")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    render = sub.add_parser("render", help="render a design to SVG or PNG")
    _add_design_options(render)
    render.add_argument("-o", "--output", help="OUT.svg or OUT.png (default: SVG on stdout)")
    render.add_argument("--size", type=int, default=1024,
                        help=f"pixels of the PNG's longer side (≤ {MAX_PNG_SIDE})")
    info = sub.add_parser("info", help="describe a design's knot: cords, crossings, PD code")
    _add_design_options(info)
    info.add_argument("--json", action="store_true", help="one JSON object on stdout")
    info.add_argument("--no-pd", action="store_true", help="skip the PD code")
    serve = sub.add_parser("serve", help="run the web service (embedded SQLite by default)")
    serve.add_argument("--host", default="127.0.0.1", help="address to listen on")
    serve.add_argument("--port", type=int, default=8000, help="port to listen on")
    serve.add_argument("--db", metavar="PATH-or-URL",
                       help="SQLite file or SQLAlchemy URL (default: data/celtic.db)")
    add_evolve_parser(sub)
    return parser


def _read_text(name: str) -> str:
    try:
        return sys.stdin.read() if name == "-" else Path(name).read_text()
    except OSError as exc:
        raise UsageError(f"cannot read {name}: {exc.strerror}") from None


def _load_design(args: argparse.Namespace) -> DesignGenotype:
    doc: dict[str, Any] = {}
    if args.design:
        try:
            text = sys.stdin.read() if args.design == "-" else Path(args.design).read_text()
        except OSError as exc:
            raise UsageError(f"cannot read {args.design}: {exc.strerror}") from None
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as exc:
            raise UsageError(f"{args.design} is not JSON: {exc.msg} at line {exc.lineno}") from None
        if not isinstance(doc, dict):
            raise UsageError(f"{args.design} must hold a JSON object with a 'grid'")
    elif args.grid is None:
        raise UsageError("give a DESIGN.json or --grid PxQ")
    grid = dict(doc.get("grid") or {}) if isinstance(doc.get("grid", {}), dict) else doc["grid"]
    if args.grid is not None and isinstance(grid, dict):
        grid["width"], grid["height"] = args.grid
    if args.breaks and isinstance(grid, dict):
        grid["breaks"] = list(grid.get("breaks") or []) + args.breaks
    doc = {**doc, "grid": grid}
    if args.flip:
        doc["flip"] = True
    return DesignGenotype.model_validate(doc)


def _json(value: Any) -> bytes:
    # orjson writes numpy arrays as JSON itself: the PD code of a 1000 × 1000 grid
    # (2 million rows) in a fraction of a second, where lists and json.dumps took 3 s.
    import orjson

    return orjson.dumps(value, option=orjson.OPT_SERIALIZE_NUMPY)


#: Rows of an array written per slice by :func:`_write_json`.
_ROWS_PER_SLICE = 65536


def _write_json(value: dict[str, Any], out: Any) -> None:
    """``value`` as one line of JSON on the binary stream ``out`` — the same bytes as
    :func:`_json` — with its arrays written a slice at a time. The PD code of a
    1000 × 1000 grid is 66 MB of text: written whole, orjson's growing buffer and
    the copy to add a newline held it two or three times over."""
    import numpy as np
    import orjson

    arrays = {k: v for k, v in value.items() if isinstance(v, np.ndarray) and v.ndim == 2}
    rest = orjson.dumps({k: v for k, v in value.items() if k not in arrays},
                        option=orjson.OPT_SERIALIZE_NUMPY)
    out.write(rest[:-1])
    separator = b"," if len(rest) > 2 else b""
    for key, array in arrays.items():
        out.write(separator + orjson.dumps(key) + b":[")
        separator = b","
        for i in range(0, array.shape[0], _ROWS_PER_SLICE):
            part = orjson.dumps(array[i:i + _ROWS_PER_SLICE], option=orjson.OPT_SERIALIZE_NUMPY)
            out.write((b"," if i else b"") + part[1:-1])
        out.write(b"]")
    out.write(b"}\n")


def _one_line(exc: ValidationError) -> str:
    more = f" (and {exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
    return error_line(exc.errors(include_input=False)[0], "design") + more


def _invalid_settings(exc: ValidationError) -> str:
    """The settings refused, each named by its environment variable."""
    return "; ".join(
        f"invalid setting CELTIC_{str(e['loc'][0]).upper()}: {error_message(e)}" if e["loc"]
        else f"invalid settings: {error_message(e)}" for e in exc.errors(include_input=False))


def _serve(args: argparse.Namespace) -> None:
    import uvicorn

    from service.app import create_app
    from service.settings import Settings, sqlite_url

    overrides: dict[str, Any] = {}
    if args.db:
        overrides["database_url"] = args.db if "://" in args.db else sqlite_url(args.db)
    try:
        settings = Settings(**overrides)
    except ValidationError as exc:  # the environment's CELTIC_* settings, not a design
        raise UsageError(_invalid_settings(exc)) from None
    uvicorn.run(create_app(settings), host=args.host, port=args.port)


def _run(args: argparse.Namespace) -> None:
    if args.command == "serve":
        _serve(args)
        return
    if args.command == "evolve":
        evolve(args, _read_text, UsageError)
        return
    from engine.knotwork import build, render_design_png, render_design_svg

    design = _load_design(args)
    knot = build(design)
    if args.command == "info":
        info = knot.info(with_pd=not args.no_pd)
        if args.json:
            sys.stdout.flush()
            _write_json(info, sys.stdout.buffer)
        else:
            for key in ("width", "height", "breaks", "cords", "open", "crossings", "free_loops"):
                print(f"{key}: {info[key]}")
            print(f"lengths: {' '.join(map(str, info['lengths']))}")
            if not args.no_pd:
                print(f"pd: {_json(info['pd']).decode()}")
        return
    out = args.output
    if out and out.lower().endswith(".png"):
        if not 1 <= args.size <= MAX_PNG_SIDE:
            raise UsageError(f"--size must be between 1 and {MAX_PNG_SIDE} pixels, got {args.size}")
        data = render_design_png(design, args.size, knot)
        Path(out).write_bytes(data)
    elif out is None or out.lower().endswith(".svg"):
        svg = render_design_svg(design, knot)
        if out is None:
            sys.stdout.write(svg)
        else:
            Path(out).write_text(svg)
    else:
        raise UsageError(f"-o wants a name ending in .svg or .png, got {out!r}")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``celtic`` console script; returns the exit status."""
    try:
        args = _parser().parse_args(argv)
        _run(args)
    except UsageError as exc:
        print(f"celtic: {exc}", file=sys.stderr)
        return 2
    except ValidationError as exc:
        print(f"celtic: invalid design: {_one_line(exc)}", file=sys.stderr)
        return 2
    except CelticError as exc:
        print(f"celtic: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"celtic: {exc.strerror or exc}: {getattr(exc, 'filename', '') or ''}".rstrip(": "),
              file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
