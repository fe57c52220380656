"""``celtic evolve SPEC.json``: run an evolution job without the server.

The engine runs in this process (``--map serial``) or a local pool (``--map
pool``, ``--processes N``); a progress bar (rich) shows the generations. Into
``--out DIR`` go ``result.json`` (the engine's result: population, hall of fame,
Pareto front and logbook, with the spec) and each hall-of-fame individual as
``hof-NN.json`` (its genotype, fitness, scores and lineage keys) and
``hof-NN.png`` (a thumbnail). Initial ids are looked up in ``--db``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

__all__ = ["add_evolve_parser", "evolve"]

THUMBNAIL_PX = 256


def add_evolve_parser(sub: Any) -> None:
    """The ``evolve`` subcommand's options."""
    p = sub.add_parser("evolve", help="run an evolution job (JobSpec JSON) without the server")
    p.add_argument("spec", help="job spec JSON file; - reads stdin")
    p.add_argument("--out", default="evolved", help="directory for result.json and the "
                   "hall of fame (default: ./evolved)")
    p.add_argument("--map", choices=["serial", "pool"], default="pool",
                   help="evaluate in this process or a local process pool (default)")
    p.add_argument("--processes", type=int, default=None, help="pool size (default: cores)")
    p.add_argument("--db", metavar="PATH-or-URL", help="database holding the spec's initial ids")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def evolve(args: argparse.Namespace, read_text: Any, usage_error: type[Exception]) -> None:
    """Run the job of ``args``; bad input raises ``usage_error`` (one line, exit 2)."""
    from pydantic import ValidationError
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

    from engine.evolution import loop
    from engine.evolution.maps import make_map
    from schemas.errors import error_line
    from schemas.evolution import JobSpec
    from service.jobs.admission import admit
    from service.jobs.execution import batches_for, run_context
    from service.kinds import KINDS
    from service.problem_documents import Refused

    try:
        spec = JobSpec.model_validate(json.loads(read_text(args.spec)))
    except json.JSONDecodeError as exc:
        raise usage_error(f"{args.spec} is not JSON: {exc.msg} at line {exc.lineno}") from None
    except ValidationError as exc:
        raise usage_error(f"invalid spec: {error_line(exc.errors()[0], 'spec')}") from None
    if args.processes is not None and not 1 <= args.processes <= 256:
        raise usage_error(f"--processes must be between 1 and 256, got {args.processes}")
    store = None
    if args.db:
        from service.settings import sqlite_url
        from service.storage.db import Database
        from service.storage.store import Store

        store = Store(Database(args.db if "://" in args.db else sqlite_url(args.db)))
    try:
        docs, layout = admit(spec, store)
    except Refused as exc:
        raise usage_error(f"invalid spec: {exc.detail}") from None
    kind = KINDS[spec.kind]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with make_map(args.map, processes=args.processes) as mapper, Progress(
        TextColumn("[bold]evolve[/] {task.description}"), BarColumn(), MofNCompleteColumn(),
        TextColumn("best {task.fields[best]}"), disable=args.quiet,
    ) as bar:
        task = bar.add_task(spec.name or spec.kind, total=spec.generations + 1, best="–")
        batches = batches_for(mapper, spec.lambda_)
        state = None
        for state in loop.run(spec, layout, docs, mapper, context=run_context(spec),
                              batches=batches):
            bar.update(task, advance=1, best=f"{state['logbook'][-1]['best']:.4f}")
    assert state is not None
    result = loop.result(state)
    (out / "result.json").write_text(json.dumps(
        {"spec": spec.model_dump(mode="json"), **result, "timings": state["timings"]},
        indent=1))
    for i, rec in enumerate(result["hall_of_fame"]):
        model = kind.schema.model_validate(rec["doc"])
        (out / f"hof-{i:02d}.json").write_text(json.dumps(
            {"kind": spec.kind, "name": f"{spec.name or spec.kind} {rec['key']}",
             "genotype": model.model_dump(mode="json"), "fitness": rec["fitness"],
             "scores": rec["scores"], "generation": rec["generation"],
             "lineage": {"key": rec["key"], "parents": rec["parents"],
                         "operator": rec["operator"]}}, indent=1))
        (out / f"hof-{i:02d}.png").write_bytes(kind.render_png(model, THUMBNAIL_PX))
    print(f"{len(result['hall_of_fame'])} individuals in the hall of fame, best "
          f"{result['hall_of_fame'][0]['fitness']:.4f}; wrote {out}/result.json")
