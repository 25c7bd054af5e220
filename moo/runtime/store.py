"""The store interface of the runtime: where the records of a run are kept, opened for
writing by the run or read-only by a report; :class:`RecordLog` is the JSON-lines store
(one record per line, :mod:`moo.runtime.jsonl_log`) of the guidance Monte Carlo and the atlas.
The SQLite store of the multiobjective study is :class:`moo.evaluations.run_store.RunStore`."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import IO, Any, Generic, Protocol, TypeVar

from moo.runtime.jsonl_log import append_jsonl, end_on_newline, read_jsonl
from moo.runtime.records import Record

__all__ = ["Store", "RecordLog", "ReadOnlyError"]

R = TypeVar("R", bound=Record)


class ReadOnlyError(RuntimeError):
    """A store opened read-only was asked to write."""


class Store(Protocol[R]):
    """Records of a run by key; ``read_only`` stores refuse writes and leave the run as
    it was when closed."""

    read_only: bool

    def put(self, record: R) -> Any: ...

    def get(self, key: str) -> R | None: ...

    def records(self) -> list[R]: ...

    def close(self) -> None: ...


class RecordLog(Generic[R]):
    """An append-only JSON-lines store of records with ``to_json``, parsed back by
    ``parse``; the last record of a key wins, a torn last line is ignored (and cut when
    opened for writing, so that its task runs again)."""

    def __init__(
        self,
        path: str | Path,
        parse: Callable[[Mapping[str, Any]], R],
        what: str,
        read_only: bool = False,
    ) -> None:
        self.path = Path(path)
        self.read_only = read_only
        self._by_key: dict[str, R] = {r.key: r for r in read_jsonl(self.path, parse, what)}
        self._fh: IO[str] | None = None
        if not read_only:
            end_on_newline(self.path, parse)
            self._fh = self.path.open("a")

    def put(self, record: R) -> R:
        """Append ``record`` (durable when this returns)."""
        if self._fh is None:
            raise ReadOnlyError(f"{self.path}: opened read-only")
        append_jsonl(self._fh, record.to_json())  # type: ignore[attr-defined]
        self._by_key[record.key] = record
        return record

    def get(self, key: str) -> R | None:
        return self._by_key.get(key)

    def __contains__(self, key: object) -> bool:
        return key in self._by_key

    def records(self) -> list[R]:
        """The records, one per key, in the order their keys were first written."""
        return list(self._by_key.values())

    def by_key(self) -> dict[str, R]:
        return dict(self._by_key)

    def __iter__(self) -> Iterator[R]:
        return iter(self.records())

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def __enter__(self) -> RecordLog[R]:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
