"""How many rows each table holds: taken before and after a refused request, nothing may change."""

from __future__ import annotations

from sqlalchemy import create_engine, func, select

from trustscout.store.models import Base


class RowCounter:
    """``counter()`` → ``{table: rows}`` over one kept-open engine (cheap to call often)."""

    def __init__(self, url: str) -> None:
        self.engine = create_engine(url)

    def __call__(self) -> dict[str, int]:
        with self.engine.connect() as conn:
            return {t.name: int(conn.execute(select(func.count()).select_from(t)).scalar_one())
                    for t in Base.metadata.sorted_tables}

    def close(self) -> None:
        self.engine.dispose()
