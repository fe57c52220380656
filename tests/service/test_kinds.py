"""The service's kinds: each engine kind extended once, with its HTTP side."""

from __future__ import annotations

import uuid

from engine import kinds as engine_kinds
from service.kinds import BUILTIN_NAMESPACE, KINDS


def test_the_service_extends_every_engine_kind_exactly_once():
    engines = [kind.engine for kind in KINDS.values()]
    assert sorted(k.name for k in engines) == sorted(engine_kinds.KINDS)
    assert all(engine_kinds.KINDS[k.name] is k for k in engines)


def test_each_kind_has_its_url_name_and_payloads():
    assert list(KINDS) == ["designs", "guide-curves", "sleeves", "forms", "compositions"]
    for name, kind in KINDS.items():
        assert kind.name == name
        for model in (kind.create, kind.patch, kind.public, kind.page, kind.render_request,
                      kind.info_model):
            assert isinstance(model, type)
        # The engine's capabilities, not copies of them.
        assert kind.schema is kind.engine.schema and kind.title == kind.engine.title
        assert kind.check is kind.engine.check and kind.info is kind.engine.info
        assert kind.render_svg is kind.engine.render_svg
        assert kind.render_png is kind.engine.render_png


def test_builtins_are_the_engines_as_read_only_documents_with_stable_ids():
    assert {n for n, k in KINDS.items() if k.builtins is not None} == {"sleeves", "forms"}
    for name in ("sleeves", "forms"):
        kind = KINDS[name]
        docs = kind.builtins()  # type: ignore[misc]
        genotypes = kind.engine.builtins()  # type: ignore[misc]
        assert [d.name for d in docs] == sorted(genotypes)
        for doc in docs:
            assert doc.kind == name and doc.builtin and doc.tags == ["builtin"]
            assert doc.genotype == genotypes[doc.name]
            assert doc.id == str(uuid.uuid5(BUILTIN_NAMESPACE, f"{name}/{doc.name}"))
