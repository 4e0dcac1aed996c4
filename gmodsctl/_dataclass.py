"""`dataclass` with its methods compiled ahead, for start-up time (issue 24, target 2).

`dataclasses.dataclass` writes each class's `__init__`, `__repr__`, `__eq__`, `__hash__`,
`__setattr__` and `__delattr__` as source text and `exec`s it: about 0.6 ms a class on
CPython 3.11, 40-55 ms of a `check` start for the package's ~90 classes. The text depends
only on the class's fields and options, so `scripts/gen_dataclass_code.py` writes every
text the package produces into `gmodsctl/_dataclass_code.py`, a plain module that Python
byte-compiles like the rest of the package. This decorator runs the standard library's
`dataclass` unchanged, except that a method whose exact text is in that module is made
from the function compiled there instead of by `exec`. The same text gives the same code
(`tests/test_dataclass.py` compares every method with the standard library's), so the
classes are ordinary dataclasses: `fields`, `replace`, `asdict` and mypy see no difference.

Nothing is read from a cache: the module is source shipped in the package. A text that is
not there (a class changed since the module was generated) is `exec`'d as usual, and so is
everything on an interpreter whose `dataclasses._create_fn` is not the one the module was
generated against. GMODSCTL_DATACLASS_EXEC=1 turns the shortcut off.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, cast

_STDLIB = getattr(dataclasses, "_create_fn", None)
_RECORD: list[str] | None = None     # the generator's list of texts (scripts/gen_dataclass_code.py)


def _code() -> dict[str, Callable[..., Any]] | None:
    """The shipped makers by text, or None where they do not apply to this interpreter."""
    if _STDLIB is None or os.environ.get("GMODSCTL_DATACLASS_EXEC"):
        return None
    try:
        from gmodsctl import _dataclass_code
    except ImportError:        # before the generator first ran
        return None
    if getattr(_STDLIB, "__code__", None) is None \
            or _STDLIB.__code__.co_code != _dataclass_code.STDLIB:
        return None
    return cast("dict[str, Callable[..., Any]]", _dataclass_code.CODE)


_CODE = _code()


def _create_fn(name: str, args: Any, body: Any, *, globals: dict[str, Any] | None = None,
               locals: dict[str, Any] | None = None,
               return_type: Any = dataclasses.MISSING) -> Any:
    """`dataclasses._create_fn` of CPython 3.11, with the compiled maker of a known text.

    The text is built exactly as the standard library builds it (the module is only used
    when that function's bytecode is the one it was generated against)."""
    if locals is None:
        locals = {}
    return_annotation = ""
    if return_type is not dataclasses.MISSING:
        locals["_return_type"] = return_type
        return_annotation = "->_return_type"
    args_text = ",".join(args)
    body_text = "\n".join(f"  {b}" for b in body)
    txt = f" def {name}({args_text}){return_annotation}:\n{body_text}"
    local_vars = ", ".join(locals.keys())
    txt = f"def __create_fn__({local_vars}):\n{txt}\n return {name}"
    if _RECORD is not None:
        _RECORD.append(txt)
    maker = _CODE.get(txt) if _CODE is not None else None
    if maker is None:
        ns: dict[str, Any] = {}
        exec(txt, globals, ns)
        return ns["__create_fn__"](**locals)
    fn = maker(**locals)
    if globals is not None and "__name__" in globals:
        fn.__module__ = globals["__name__"]    # as a function exec'd in the class's module
    return fn


def _process(cls: type, options: dict[str, Any]) -> Any:
    if (_CODE is None and _RECORD is None) or _STDLIB is None:
        return dataclasses.dataclass(cls, **options)
    vars(dataclasses)["_create_fn"] = _create_fn
    try:
        return dataclasses.dataclass(cls, **options)
    finally:
        vars(dataclasses)["_create_fn"] = _STDLIB


if TYPE_CHECKING:
    from dataclasses import dataclass as dataclass
else:
    def dataclass(cls=None, /, **options):
        """`dataclasses.dataclass`, with the methods made from the shipped code."""
        if cls is None:
            return lambda c: _process(c, options)
        return _process(cls, options)
