"""A StopFlag the tests share (wisardq.output.single_run.StopFlag), importable from every test as robot_files is."""

from __future__ import annotations


class StopAfter:
    """A StopFlag that asks for a stop once ``chunks`` chunks have run."""

    def __init__(self, chunks: int) -> None:
        self.asked, self.chunks, self.entered = 0, chunks, 0

    def __enter__(self) -> StopAfter:
        self.entered += 1
        return self

    def __exit__(self, *exc: object) -> None:
        return None

    @property
    def requested(self) -> bool:
        self.asked += 1
        return self.asked > self.chunks
