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
import re
import secrets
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


SHM_DIR = Path("/dev/shm")
"""Where Linux keeps shared-memory blocks (a tmpfs, 64 MB by default in a Docker container)."""
NAME_PREFIX = "evakit-"
"""Blocks are named ``evakit-<pid of the server>-<random hex>``."""
_NAME = re.compile(r"evakit-(\d+)-[0-9a-f]+")


class _Block(shared_memory.SharedMemory):
    """A shared-memory block whose mapping lives exactly as long as something uses it.

    :class:`~multiprocessing.shared_memory.SharedMemory` unmaps its pages when it is closed or
    collected, even while numpy arrays still point into them (numpy keeps a reference to the
    mapping, not a buffer export), and the next read of such an array crashes the process. Here
    the arrays' reference to the mapping is what keeps it: this object never unmaps it, and
    its file descriptor is closed at once (the mapping holds its own). A block that is made is
    given its pages at once (``posix_fallocate``): on a full tmpfs that raises ``OSError``
    here rather than killing the process with SIGBUS when the recording reaches the page.
    """

    def __init__(self, name: str, create: bool = False, size: int = 0) -> None:
        super().__init__(name=name, create=create, size=size)
        try:
            if create and hasattr(os, "posix_fallocate"):
                os.posix_fallocate(self._fd, 0, size)
        except OSError:
            self.unlink()
            raise
        finally:
            if self._fd >= 0:
                os.close(self._fd)
                self._fd = -1

    def __del__(self) -> None:  # the mapping goes with the last array on it (see above)
        pass


def sweep_stale_blocks(directory: Path = SHM_DIR) -> list[str]:
    """Remove the blocks left by evakit servers that are gone (killed with their workers,
    so that nothing could remove them); returns their names. Blocks of running processes stay.
    """
    removed = []
    try:
        entries = list(directory.iterdir())
    except OSError:
        return removed
    for entry in entries:
        m = _NAME.fullmatch(entry.name)
        if m is None or _alive(int(m.group(1))):
            continue
        with contextlib.suppress(OSError):
            entry.unlink()
            removed.append(entry.name)
    return removed


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # another user's process (EPERM): alive
        return True
    return True


def _views(buf, fields) -> dict[str, np.ndarray]:
    return {key: np.ndarray(shape, dtype=np.dtype(dtype), buffer=buf, offset=offset)
            for key, shape, dtype, offset in fields}


class SharedFrames:
    """Arrays in one shared-memory block that this process made (and removes).

    Parameters
    ----------
    fields : mapping of key to (shape, dtype)
        The arrays (their contents start undefined, as :func:`numpy.empty`'s).

    Raises
    ------
    OSError
        The block cannot be made at its full size (a full ``/dev/shm``).
    """

    def __init__(self, fields: Mapping[str, tuple[tuple[int, ...], str]]) -> None:
        layout, size = _layout(fields)
        name = f"{NAME_PREFIX}{os.getpid()}-{secrets.token_hex(6)}"
        self._shm = _Block(name=name, create=True, size=size)
        self.layout = FramesLayout(self._shm.name, layout)
        self.arrays = _views(self._shm.buf, layout)
        self.released = False

    @property
    def layout_keys(self) -> tuple[str, ...]:
        """The arrays' keys."""
        return tuple(f[0] for f in self.layout.fields)

    def release(self) -> None:
        """Remove the block's name (nothing can open it any more); its pages go when the last
        array on them does. Safe to call twice."""
        if not self.released:
            self.released = True
            with contextlib.suppress(FileNotFoundError):
                self._shm.unlink()


def attach(layout: FramesLayout) -> dict[str, np.ndarray]:
    """The arrays of the block of ``layout``, opened in this process.

    The process that made the block removes it; the mapping here lasts as long as the arrays.
    Python < 3.13 registers a block that a process merely opens with the resource tracker too;
    a worker started by :mod:`multiprocessing` shares its parent's tracker, where the name is
    registered already, so that changes nothing.

    Parameters
    ----------
    layout : FramesLayout

    Returns
    -------
    dict of str to ndarray

    Raises
    ------
    FileNotFoundError
        The block was removed.
    """
    return _views(_Block(name=layout.name).buf, layout.fields)
