"""Public names of a package imported on first use (PEP 562), so that ``import wits`` stays cheap.

``import wits`` used to import every subpackage and with them numba, scipy, rasterio and the client:
1–3 s and ~150 MB before ``wits --help`` printed a line, and the same again in every server and CLI
process. A package lists its public names and where they live; each is imported the first time it is
used, and ``dir()``, ``from package import name`` and type checkers (which read the
``TYPE_CHECKING`` imports next to the table) see them as before.
"""
from __future__ import annotations

import importlib
from collections.abc import Callable


def exports(namespace: dict, names: dict[str, str]) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for the package whose globals are ``namespace``.

    Parameters
    ----------
    namespace : dict
        The package's ``globals()``; a name once imported is kept there (later lookups are plain).
    names : dict
        Public name -> ``".module"`` (the submodule itself) or ``".module:attribute"``, relative to
        the package.

    Examples
    --------
    >>> space = {"__name__": "wits"}
    >>> getattr_, dir_ = exports(space, {"InputError": ".errors:InputError", "errors": ".errors"})
    >>> getattr_("InputError").__name__, getattr_("errors").__name__, "InputError" in space
    ('InputError', 'wits.errors', True)
    >>> getattr_("Missing")
    Traceback (most recent call last):
    ...
    AttributeError: module 'wits' has no attribute 'Missing'
    """
    package = namespace["__name__"]

    def __getattr__(name: str):
        try:
            where = names[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        module, _, attribute = where.partition(":")
        value = importlib.import_module(module, package)
        if attribute:
            value = getattr(value, attribute)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(names))

    return __getattr__, __dir__
