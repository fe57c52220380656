"""Whether a job spec can run: its initial documents, its layout and its size.

:func:`admit` resolves the spec's ``initial`` ids to stored documents of the
kind (references inline, through the kind's ``prepare``), builds the genome
layout and checks every document fits it, and bounds the work. Each refusal is
a :class:`~service.problem_documents.Refused` naming the field as a JSON pointer
into the spec (``/initial/2``, ``/init/grid/width``) and the limit: a 422 over
HTTP, one line from ``celtic evolve --db``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from pydantic import ValidationError

from engine.evolution.genome import GenomeError, Layout
from engine.evolution.layouts import layout_for
from schemas.errors import error_line, json_pointer
from schemas.evolution import MAX_WORK, JobSpec
from service.kinds import KINDS
from service.problem_documents import Refused, refused, validation_problems
from service.storage.errors import NotFound

if TYPE_CHECKING:  # the store (SQLAlchemy) is the server's; workers never open it
    from service.storage.store import Store

__all__ = ["admit", "fit_layout", "resolve_initial", "work_of"]


def _refuse(field: str, message: str, limit: Any = None) -> Refused:
    return refused(field, message, limit=limit)


def resolve_initial(spec: JobSpec, store: Store | None) -> list[dict[str, Any]]:
    """The initial documents of ``spec``, validated, references resolved."""
    if spec.initial and store is None:
        raise _refuse("/initial", "stored ids need a database")
    kind = KINDS[spec.kind]
    docs = []
    for i, id_ in enumerate(spec.initial):
        field = json_pointer(["initial", i])
        try:
            stored = store.get(spec.kind, str(id_))  # type: ignore[union-attr]
        except NotFound:
            raise _refuse(field, f"no stored {spec.kind} with id {id_}") from None

        def lookup(other: str, ref: str, where: str, field: str = field) -> dict[str, Any]:
            # ``where`` points into the stored document, not into the spec: the spec's
            # field is the id that named the document.
            try:
                return store.get(other, ref).genotype  # type: ignore[union-attr]
            except NotFound:
                raise _refuse(field, f"its {where} names no stored {other} with id {ref}"
                              ) from None

        try:
            model = kind.schema.model_validate(stored.genotype)
        except ValidationError as exc:
            first = exc.errors(include_input=False)[0]
            first = {**first, "loc": ("genotype", *first.get("loc", ()))}
            raise _refuse(field, f"the stored document is not valid: {error_line(first)}"
                          ) from None
        if kind.prepare is not None:
            model = kind.prepare(model, lookup)
        docs.append(model.model_dump(mode="json"))
    return docs


def work_of(spec: JobSpec, layout: Layout) -> int:
    """population × generations × genes (generation 0 counts as one)."""
    return spec.population * max(1, spec.generations) * len(layout)


def admit(spec: JobSpec, store: Store | None) -> tuple[list[dict[str, Any]], Layout]:
    """The resolved initial documents and the layout, or :class:`Refused` (a 422 over HTTP)."""
    docs = resolve_initial(spec, store)
    return docs, fit_layout(spec, docs)


def fit_layout(spec: JobSpec, docs: list[dict[str, Any]]) -> Layout:
    """The job's genome layout, once every resolved document fits it and the work is bounded.

    The engine part of :func:`admit` (a layout walks the template, and a design's
    walks its grid): the server runs it in a worker process.
    """
    kind = KINDS[spec.kind]
    where = "/initial/0" if docs else ("/init" if spec.kind == "designs" else "/init/template")
    try:
        # A template the spec wrote itself must be a document of the kind, before the
        # layout walks it.
        if not docs and spec.kind != "designs":
            kind.schema.model_validate(spec.init.template)
        layout = layout_for(kind.engine.name, spec.init, docs[0] if docs else None)
        if not docs:
            kind.schema.model_validate(layout.template)
    except GenomeError as exc:
        raise _refuse(where, str(exc)) from None
    except ValidationError as exc:
        prefix: list[Any] = ["initial", 0] if docs else (
            ["init"] if spec.kind == "designs" else ["init", "template"])
        if exc.title == "Style" and not docs:  # init.style, checked on its own
            prefix = ["init", "style"]
        spec_doc = {"initial": docs, "init": spec.init.model_dump(mode="json")}
        raise Refused(validation_problems(exc.errors(include_input=False), prefix, spec_doc)
                      ) from None
    except (KeyError, IndexError, TypeError, ValueError, AttributeError) as exc:
        # e.g. init.grid {"width": "six"}: the layout cannot be built from it.
        raise _refuse(where, f"cannot build the job's genome from it ({exc!r})") from None
    for i, doc in enumerate(docs):
        try:
            layout.encode(doc)
        except GenomeError as exc:
            raise _refuse(json_pointer(["initial", i]), f"does not fit the job's layout: {exc}"
                          ) from None
    work = work_of(spec, layout)
    if work > MAX_WORK:
        raise _refuse("/population", f"population × generations × genes = {spec.population} × "
                      f"{max(1, spec.generations)} × {len(layout)} = {work} is over the limit",
                      MAX_WORK)
    return layout
