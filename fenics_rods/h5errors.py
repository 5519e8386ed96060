"""What HDF5 says when DOLFINx's XDMF writes fail, which DOLFINx itself does not always tell
(ctypes on the libhdf5 DOLFINx loaded; no DOLFINx here).

Measured with DOLFINx 0.11 (HDF5 1.14.6) on a full tmpfs:

* serially, a field's data goes to HDF5's sieve buffer and reaches the disk in the
  ``H5Dclose`` that ends ``write_function``, whose status DOLFINx does not check: the write
  "succeeds", HDF5 prints a 17-frame error stack per field, and closing the file after more
  such writes fails an assertion in HDF5 (SIGABRT, exit 134) with the staging folder and
  the lock left behind;
* on 2 ranks (MPI-IO) ``write_function`` raises ``RuntimeError("Failed to write HDF5 local
  dataset.")`` on every rank; afterwards the file can never be closed: ``close`` raises, the
  C++ destructor then calls ``std::terminate`` and ``MPI_Finalize`` fails HDF5 assertions;
* the XDMF file (XML, rewritten whole on rank 0 at every write) is left truncated and no
  error is reported at all.

So :func:`watching` replaces HDF5's printing of its error stack (``H5Eset_auto2``) by a
record of it, that fenics_rods.io reads after each write; :func:`keep` holds a file that
failed and could not be closed (under MPI, any that failed) so that it is never destroyed,
and the CLI ends such a process with ``os._exit`` after its clean-up (:func:`unclosable`):
a normal exit would close it again and abort (measured: an assertion in HDF5's error stack
at exit, after a failed serial close). Outside :func:`watching`, HDF5's own
printing is kept. Where libhdf5 cannot be found (no ``/proc/self/maps``) nothing is hooked:
the writers' other checks (a ``RuntimeError``, the XDMF file's last tag) still see a full
disk.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import os
import re
from collections.abc import Iterator

#: errors whose system text names the failure better than HDF5's own words
_KNOWN = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EIO, errno.EROFS, errno.EACCES)

_state: dict = {"lib": None, "hooked": False, "watching": 0}
_records: list[str] = []  # HDF5 error descriptions since the last take()
_kept: list[object] = []  # files that cannot be closed (see keep)


class _Error(ctypes.Structure):  # H5E_error2_t
    _fields_ = [
        ("cls_id", ctypes.c_int64),
        ("maj_num", ctypes.c_int64),
        ("min_num", ctypes.c_int64),
        ("line", ctypes.c_uint),
        ("func_name", ctypes.c_char_p),
        ("file_name", ctypes.c_char_p),
        ("desc", ctypes.c_char_p),
    ]


_WALK = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_uint, ctypes.POINTER(_Error), ctypes.c_void_p)
_AUTO = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_int64, ctypes.c_void_p)


def _walk(_n: int, error, _data) -> int:
    desc = error.contents.desc
    _records.append(desc.decode(errors="replace") if desc else "")
    return 0


def _auto(stack: int, _data) -> int:
    lib = _state["lib"]
    if _state["watching"]:
        lib.H5Ewalk2(stack, 0, _WALK_CB, None)  # H5E_WALK_UPWARD: the failed write first
    else:
        lib.H5Eprint2(stack, None)  # what HDF5 does without the hook
    return 0


_WALK_CB, _AUTO_CB = _WALK(_walk), _AUTO(_auto)  # module-level: never garbage-collected


def _libhdf5() -> str | None:
    """The path of the libhdf5 this process has loaded (DOLFINx's), or None."""
    try:
        with open("/proc/self/maps") as maps:
            for line in maps:
                found = re.search(r"(/\S*/libhdf5\.so[.\d]*)$", line.strip())
                if found:
                    return found.group(1)
    except OSError:
        pass
    return None


def install() -> bool:
    """Hook HDF5's error printing (once; call after DOLFINx's io is loaded); False where
    libhdf5 cannot be found."""
    if _state["hooked"]:
        return True
    path = _libhdf5()
    if path is None:
        return False
    try:
        lib = ctypes.CDLL(path)
        lib.H5Eset_auto2.argtypes = [ctypes.c_int64, _AUTO, ctypes.c_void_p]
        lib.H5Ewalk2.argtypes = [ctypes.c_int64, ctypes.c_uint, _WALK, ctypes.c_void_p]
        lib.H5Eprint2.argtypes = [ctypes.c_int64, ctypes.c_void_p]
        _state["lib"] = lib
        _state["hooked"] = lib.H5Eset_auto2(0, _AUTO_CB, None) >= 0  # 0: H5E_DEFAULT
    except (OSError, AttributeError):
        return False
    return _state["hooked"]


@contextlib.contextmanager
def watching() -> Iterator[None]:
    """Within it, HDF5 errors are recorded for :func:`take` instead of printed."""
    _state["watching"] += 1
    try:
        yield
    finally:
        _state["watching"] -= 1


def take() -> str | None:
    """The failure HDF5 recorded since the last call, in the system's words where its stack
    has them ("No space left on device"), else HDF5's; None if there was none."""
    if not _records:
        return None
    text = "\n".join(_records)
    _records.clear()
    return reason(text) or (text.splitlines()[0] or "HDF5 failed to write")


def reason(text: str) -> str | None:
    """The system's text of a known failure that ``text`` mentions (an HDF5 stack: the
    serial driver writes "error message = 'No space left on device'", MPI-IO "Other I/O error
    No space left on device")."""
    for code in _KNOWN:
        if os.strerror(code) in text:
            return os.strerror(code)
    return None


def keep(file: object) -> None:
    """Hold a file that failed and could not be closed: destroying it would end the process
    (its C++ destructor closes it again). The extra reference keeps it even through the
    interpreter's shutdown."""
    _kept.append(file)
    ctypes.pythonapi.Py_IncRef(ctypes.py_object(file))


def unclosable() -> bool:
    """Whether this process holds a file that must never be closed (the CLI then ends the
    process with ``os._exit`` once the results are cleaned up)."""
    return bool(_kept)


__all__ = ["install", "keep", "reason", "take", "unclosable", "watching"]
