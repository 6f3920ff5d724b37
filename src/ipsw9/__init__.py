"""ipsw9: reproducible analyses of the Ninth PIMS Industrial Problem Solving Workshop (2005)."""

import sys as _sys

__version__ = "0.1.0"

_default_excepthook = _sys.excepthook


def _user_error_hook(exc_type, exc, tb):  # type: ignore[no-untyped-def]
    # A bad user file (ipsw9.io.InputError) ends a script with its one-line message naming the
    # file, row and column, not with a traceback from deep inside; anything else is a bug and
    # keeps its traceback.
    if getattr(exc_type, "ipsw9_input_error", False):
        print(f"error: {exc}", file=_sys.stderr)
        return
    _default_excepthook(exc_type, exc, tb)


_sys.excepthook = _user_error_hook
