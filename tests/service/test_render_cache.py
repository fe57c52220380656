"""The render cache: bounded LRU in memory, bounded disk tier, canonical keys."""

from __future__ import annotations

import os
import threading

import pytest

from service.rendering import cache as render_cache
from service.rendering.cache import ENGINE_VERSION, RenderCache

GENOTYPE = '{"grid": {"width": 4, "height": 3, "breaks": [{"at": [1, 2]}]}, "flip": false}'
REORDERED = '{"flip":false,"grid":{"breaks":[{"at":[1,2]}],"height":3,"width":4}}'


def key(n: int) -> str:
    return RenderCache.key_for("designs", f'{{"grid": {{"width": {n}, "height": 1}}}}', "svg", None)


# -- keys -------------------------------------------------------------------------


def test_key_ignores_key_order_and_whitespace():
    a = RenderCache.key_for("designs", GENOTYPE, "png", 256)
    b = RenderCache.key_for("designs", REORDERED, "png", 256)
    assert a == b
    assert len(a) == 64 and int(a, 16) >= 0


def test_key_depends_on_every_parameter():
    base = RenderCache.key_for("designs", GENOTYPE, "png", 256)
    others = {
        RenderCache.key_for("designs", GENOTYPE, "png", 257),
        RenderCache.key_for("designs", GENOTYPE, "svg", None),
        RenderCache.key_for("forms", GENOTYPE, "png", 256),
        RenderCache.key_for("designs", GENOTYPE.replace("false", "true"), "png", 256),
        RenderCache.key_for("designs", GENOTYPE.replace("[1, 2]", "[2, 1]"), "png", 256),
    }
    assert base not in others and len(others) == 5


def test_key_includes_the_engine_version(monkeypatch):
    assert ENGINE_VERSION  # a non-empty version string is hashed into every key
    assert "+r" in ENGINE_VERSION
    key = RenderCache.key_for("designs", GENOTYPE, "png", 256)
    monkeypatch.setattr(render_cache, "ENGINE_VERSION", ENGINE_VERSION + "1")
    assert RenderCache.key_for("designs", GENOTYPE, "png", 256) != key  # a new engine, new keys


def test_key_refuses_non_json():
    with pytest.raises(ValueError):
        RenderCache.key_for("designs", "{not json", "svg", None)


# -- memory tier --------------------------------------------------------------------


def test_get_miss_then_hit_and_stats():
    cache = RenderCache(1000)
    assert cache.get(key(1)) is None
    cache.put(key(1), b"abc")
    assert cache.get(key(1)) == b"abc"
    st = cache.stats()
    assert (st["hits"], st["misses"], st["bytes"], st["entries"]) == (1, 1, 3, 1)


def test_eviction_by_total_bytes():
    cache = RenderCache(100)
    for n in range(3):
        cache.put(key(n), bytes([n]) * 40)
    assert cache.get(key(0)) is None  # 120 > 100: the oldest went
    assert cache.get(key(1)) == b"\x01" * 40
    assert cache.get(key(2)) == b"\x02" * 40
    assert cache.stats()["bytes"] == 80 and cache.stats()["entries"] == 2


def test_lru_order_follows_use_not_insertion():
    cache = RenderCache(100)
    cache.put(key(0), b"a" * 40)
    cache.put(key(1), b"b" * 40)
    assert cache.get(key(0)) is not None  # 0 is now the most recent
    cache.put(key(2), b"c" * 40)
    assert cache.get(key(1)) is None
    assert cache.get(key(0)) == b"a" * 40
    assert cache.get(key(2)) == b"c" * 40


def test_replacing_an_entry_recounts_its_bytes():
    cache = RenderCache(100)
    cache.put(key(0), b"a" * 60)
    cache.put(key(0), b"b" * 10)
    assert cache.stats()["bytes"] == 10 and cache.stats()["entries"] == 1
    assert cache.get(key(0)) == b"b" * 10


def test_an_entry_bigger_than_the_bound_is_not_kept():
    cache = RenderCache(10)
    cache.put(key(0), b"small")
    cache.put(key(1), b"x" * 11)
    assert cache.get(key(1)) is None
    assert cache.get(key(0)) == b"small"


def test_concurrent_use_keeps_the_bound_and_the_count():
    cache = RenderCache(5000)
    keys = [key(n) for n in range(200)]

    def work(offset: int) -> None:
        for i in range(2000):
            k = keys[(i * 7 + offset) % len(keys)]
            if cache.get(k) is None:
                cache.put(k, k.encode() * ((i % 3) + 1))

    threads = [threading.Thread(target=work, args=(t,)) for t in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    st = cache.stats()
    assert st["bytes"] <= 5000
    assert st["bytes"] == sum(len(v) for v in cache._mem.values())
    assert st["hits"] + st["misses"] == 8 * 2000


# -- disk tier ----------------------------------------------------------------------


def test_disk_entries_survive_a_new_instance(tmp_path):
    first = RenderCache(1000, tmp_path)
    first.put(key(0), b"<svg/>")
    second = RenderCache(1000, tmp_path)
    assert second.stats()["disk_entries"] == 1
    assert second.get(key(0)) == b"<svg/>"
    assert second.stats()["disk_hits"] == 1
    assert second.stats()["entries"] == 1  # promoted into memory
    assert second.get(key(0)) == b"<svg/>"
    assert second.stats()["disk_hits"] == 1


def test_disk_is_used_after_memory_eviction(tmp_path):
    cache = RenderCache(50, tmp_path, disk_max_bytes=1000)
    cache.put(key(0), b"a" * 40)
    cache.put(key(1), b"b" * 40)  # evicts 0 from memory, not from disk
    assert cache.get(key(0)) == b"a" * 40
    assert cache.stats()["disk_hits"] == 1


def test_disk_bound_evicts_the_least_recently_used_files(tmp_path):
    cache = RenderCache(1000, tmp_path, disk_max_bytes=100)
    for n in range(3):
        cache.put(key(n), b"z" * 40)
    names = {p.name for p in tmp_path.iterdir()}
    assert names == {f"{key(1)}.bin", f"{key(2)}.bin"}
    assert cache.stats()["disk_bytes"] == 80


def test_disk_order_after_restart_is_by_mtime(tmp_path):
    cache = RenderCache(1000, tmp_path, disk_max_bytes=1000)
    for n in range(3):
        cache.put(key(n), b"z" * 40)
    # Make 2 the oldest and 0 the newest.
    for n, t in ((2, 1_000_000), (1, 2_000_000), (0, 3_000_000)):
        os.utime(tmp_path / f"{key(n)}.bin", (t, t))
    smaller = RenderCache(1000, tmp_path, disk_max_bytes=80)
    assert smaller.stats()["disk_entries"] == 2
    assert not (tmp_path / f"{key(2)}.bin").exists()
    assert smaller.get(key(2)) is None
    assert smaller.get(key(0)) == b"z" * 40


def test_a_torn_temporary_file_is_never_served_and_is_cleaned(tmp_path):
    (tmp_path / ".tmp-abandoned").write_bytes(b"half a pic")
    (tmp_path / "README").write_text("not ours")  # foreign files are left alone
    cache = RenderCache(1000, tmp_path)
    assert not (tmp_path / ".tmp-abandoned").exists()
    assert (tmp_path / "README").exists()
    assert cache.stats()["disk_entries"] == 0


def test_writes_leave_no_temporary_files(tmp_path):
    cache = RenderCache(1000, tmp_path)
    for n in range(5):
        cache.put(key(n), b"png" * n)
    assert all(p.name.endswith(".bin") for p in tmp_path.iterdir())


def test_a_file_removed_behind_our_back_is_a_miss(tmp_path):
    cache = RenderCache(10, tmp_path, disk_max_bytes=1000)
    cache.put(key(0), b"q" * 20)  # too big for memory: disk only
    (tmp_path / f"{key(0)}.bin").unlink()
    assert cache.get(key(0)) is None
    assert cache.stats()["disk_entries"] == 0


def test_disk_refuses_keys_that_are_not_digests(tmp_path):
    cache = RenderCache(10, tmp_path)
    with pytest.raises(ValueError):
        cache.put("../../etc/passwd", b"x")
