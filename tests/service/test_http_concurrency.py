"""Many clients updating one design with If-Match: no lost update, no "database is locked"."""

from __future__ import annotations

from collections import Counter
from concurrent.futures import ThreadPoolExecutor

import httpx

from tests.service.conftest import Server, create

THREADS = 8
ATTEMPTS = 12


def test_concurrent_if_match_updates_lose_nothing(server: Server) -> None:
    with httpx.Client(base_url=server.url, timeout=30) as c:
        id_ = create(c, "contended").json()["id"]

    def worker(n: int) -> list[tuple[int, str]]:
        out = []
        with httpx.Client(base_url=server.url, timeout=30) as c:
            for i in range(ATTEMPTS):
                current = c.get(f"/v1/designs/{id_}")
                etag = current.headers["etag"]
                tags = sorted({*current.json()["tags"], f"w{n}-{i}"})[-32:]
                if i % 2:
                    r = c.patch(f"/v1/designs/{id_}", json={"tags": tags},
                                headers={"If-Match": etag})
                else:
                    r = c.put(f"/v1/designs/{id_}",
                              json={"name": f"w{n}-{i}", "tags": tags,
                                    "genotype": current.json()["genotype"]},
                              headers={"If-Match": etag})
                out.append((r.status_code, r.text))
        return out

    with ThreadPoolExecutor(THREADS) as pool:
        results = [x for batch in pool.map(worker, range(THREADS)) for x in batch]
    statuses = Counter(status for status, _ in results)
    assert set(statuses) <= {200, 412}, [t for s, t in results if s not in (200, 412)][:3]
    assert statuses[200] >= 1
    final = httpx.get(f"{server.url}/v1/designs/{id_}").json()
    assert final["version"] == statuses[200] + 1
    assert not any("locked" in text for _, text in results)
    assert "database is locked" not in server.output()
    print(f"{THREADS}×{ATTEMPTS} updates: {dict(statuses)}")
