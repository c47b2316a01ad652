"""A live trial's recorded frames in one shared-memory block, readable by the worker process.

The live server records each step into arrays that the trial worker
(:mod:`evakit.web.workers`) saves when the trial ends. Sent through a pipe, those arrays
(1.2 MB for 8 agents and 8 s, 8 MB for a minute) were pickled by a thread of the server that
held the GIL for up to 10 ms while the event loop waited for it to step the other sessions.
Kept here instead, in a :class:`multiprocessing.shared_memory.SharedMemory` block, the worker
maps the same pages and the server sends only the block's name and layout.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Mapping
from dataclasses import dataclass
from multiprocessing import shared_memory
from pathlib import Path

import numpy as np

ALIGN = 64
"""Byte alignment of every array in the block."""


@dataclass(frozen=True)
class FramesLayout:
    """Where each array lies in a block: picklable, what the worker gets.

    Attributes
    ----------
    name : str
        The shared-memory block's name.
    fields : tuple of (key, shape, dtype string, byte offset)
    """

    name: str
    fields: tuple[tuple[str, tuple[int, ...], str, int], ...]


def _layout(fields: Mapping[str, tuple[tuple[int, ...], str]]):
    out, offset = [], 0
    for key, (shape, dtype) in fields.items():
        out.append((key, tuple(int(s) for s in shape), np.dtype(dtype).str, offset))
        size = int(np.prod(shape, dtype=np.int64)) * np.dtype(dtype).itemsize
        offset += -(-size // ALIGN) * ALIGN
    return tuple(out), max(offset, 1)


def block_size(fields: Mapping[str, tuple[tuple[int, ...], str]]) -> int:
    """Bytes of the block that :class:`SharedFrames` makes for ``fields``."""
    return _layout(fields)[1]


SHM_DIR = Path("/dev/shm")
"""Where Linux keeps shared-memory blocks (a tmpfs, 64 MB by default in a Docker container)."""


def room_for(size: int, directory: Path = SHM_DIR) -> bool:
    """Whether a block of ``size`` bytes fits, twice over, in the free space of ``directory``.

    A block is made at its full size at once but its pages are only taken when written; a
    tmpfs that fills up while the recording is written kills the process with SIGBUS instead of
    raising an error, so a trial that might not fit is recorded in private memory instead.
    Where the directory does not exist (not Linux) this says yes.
    """
    try:
        st = os.statvfs(directory)
    except (OSError, AttributeError):
        return True
    return 2 * size <= st.f_bavail * st.f_frsize


def _views(buf, fields) -> dict[str, np.ndarray]:
    return {key: np.ndarray(shape, dtype=np.dtype(dtype), buffer=buf, offset=offset)
            for key, shape, dtype, offset in fields}


class SharedFrames:
    """Arrays in one shared-memory block that this process made (and removes).

    Parameters
    ----------
    fields : mapping of key to (shape, dtype)
        The arrays (their contents start undefined, as :func:`numpy.empty`'s).
    """

    def __init__(self, fields: Mapping[str, tuple[tuple[int, ...], str]]) -> None:
        layout, size = _layout(fields)
        self._shm = shared_memory.SharedMemory(create=True, size=size)
        self.layout = FramesLayout(self._shm.name, layout)
        self.arrays = _views(self._shm.buf, layout)

    @property
    def layout_keys(self) -> tuple[str, ...]:
        """The arrays' keys."""
        return tuple(f[0] for f in self.layout.fields)

    def release(self) -> None:
        """Remove the block (the pages go when the last view of them is gone)."""
        self.arrays = {}
        # views still held elsewhere (the recorder's) are unmapped when they are collected
        with contextlib.suppress(BufferError):
            self._shm.close()
        with contextlib.suppress(FileNotFoundError):
            self._shm.unlink()


def attach(layout: FramesLayout):
    """Open the block of ``layout`` in this process: (its arrays, a function that closes it).

    The process that made the block removes it. Python < 3.13 registers a block that a
    process merely opens with the resource tracker too; a worker started by
    :mod:`multiprocessing` shares its parent's tracker, where the name is registered already,
    so that changes nothing. Call the close function when the arrays are no longer used.
    """
    shm = shared_memory.SharedMemory(name=layout.name)

    def close() -> None:
        with contextlib.suppress(BufferError):
            shm.close()

    return _views(shm.buf, layout.fields), close
