"""The service's settings: one object, read from ``CELTIC_*`` environment variables.

Tests and ``celtic serve`` build a :class:`Settings` and hand it to
``create_app``; nothing reads the environment at import time.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Literal

from pydantic import Field, field_validator, model_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

from engine.limits import MAX_PNG_SIDE
from schemas.grid import MAX_GRID_SIZE
from service.grid_limit import DEFAULT_MAX_GRID_SIZE

__all__ = ["MIN_RENDER_PX", "Settings", "get_settings", "sqlite_url"]

#: Smallest PNG the API renders.
MIN_RENDER_PX = 16


def sqlite_url(path: str | Path) -> str:
    """The SQLAlchemy URL of an SQLite database file."""
    return f"sqlite:///{Path(path).expanduser().resolve()}"


class Settings(BaseSettings):
    """Everything the service can be told; each field also reads ``CELTIC_<NAME>``."""

    model_config = SettingsConfigDict(env_prefix="CELTIC_", extra="ignore")

    data_dir: Path = Field(Path("./data"), description="home of the default SQLite database")
    database_url: str = Field(
        "", description="SQLAlchemy URL; default sqlite:///<data_dir>/celtic.db"
    )
    render_timeout_s: float = Field(
        10.0, gt=0, le=3600,
        description="time limit of one computation in a worker (render, info, check, import), "
        "counted from when a worker starts it",
    )
    render_cache_bytes: int = Field(64 * 2**20, ge=0, description="bound of the render cache")
    render_cache_dir: Path | None = Field(
        None, description="disk tier of the render cache; default <data_dir>/render-cache"
    )
    render_workers: int = Field(
        0, ge=0, le=256, description="computations that run at once; 0 = one per core"
    )
    worker_spares: int = Field(
        1, ge=0, le=16, description="warm worker processes kept beyond render_workers, ready "
        "to replace one that is killed",
    )
    worker_memory_mb: int = Field(
        3072, ge=0, description="address-space limit of each worker process, MiB; 0 = none",
    )
    render_queue: int = Field(
        # Waiting costs a coroutine, not a process: the waiting time is the real bound.
        64, ge=0, description="computations that may wait for a busy worker before a 503"
    )
    render_queue_wait_s: float = Field(
        5.0, ge=0, le=600, description="how long a computation may wait for a worker "
        "before a 503 with Retry-After",
    )
    max_body_bytes: int = Field(2**20, ge=1, description="largest request body")
    max_grid_size: int = Field(
        DEFAULT_MAX_GRID_SIZE, ge=1, le=MAX_GRID_SIZE,
        description="largest grid width or height the service accepts (the engine's: "
                    f"{MAX_GRID_SIZE})")
    max_render_px: int = Field(
        4096, ge=MIN_RENDER_PX, le=MAX_PNG_SIDE, description="largest PNG side"
    )
    thumbnail_px: int = Field(256, ge=MIN_RENDER_PX, description="width of thumbnail.png")
    max_jobs: int = Field(2, ge=1, le=64, description="evolution jobs running at once")
    max_queued_jobs: int = Field(
        16, ge=0, description="jobs that may wait beyond those running before POST is refused"
    )
    job_map: Literal["pool", "serial"] = Field(
        "pool", description="where a job's individuals are evaluated: a process pool or serially"
    )
    job_processes: int = Field(0, ge=0, description="evaluation processes per job; 0 = cores")
    dask_scheduler: str | None = Field(
        None, description="a Dask scheduler address (tcp://host:8786): evaluate jobs there "
        "(needs the optional [dask] extra)"
    )

    @field_validator("dask_scheduler")
    @classmethod
    def _dask_installed(cls, address: str | None) -> str | None:
        # Refused at start, naming the setting: not a job failing later in its worker.
        from engine.evolution.maps import DASK_MISSING, dask_installed

        if address and not dask_installed():
            raise ValueError(f"a scheduler is set, but {DASK_MISSING}")
        return address

    @model_validator(mode="after")
    def _default_database(self) -> Settings:
        if not self.database_url:
            self.database_url = sqlite_url(self.data_dir / "celtic.db")
        self.thumbnail_px = min(self.thumbnail_px, self.max_render_px)
        if self.render_cache_dir is None:
            self.render_cache_dir = self.data_dir / "render-cache"
        return self


@lru_cache
def get_settings() -> Settings:
    """The settings of the environment, read once."""
    return Settings()
