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

import abc
import dataclasses
import os
import sys
import types
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, TypeVar, cast

_T = TypeVar("_T")
_STDLIB = getattr(dataclasses, "_create_fn", None)
_RECORD: list[str] | None = None     # the generator's list of texts (scripts/gen_dataclass_code.py)


def _applies() -> bool:
    """Whether the shipped makers apply to this interpreter."""
    if _STDLIB is None or os.environ.get("GMODSCTL_DATACLASS_EXEC"):
        return False
    try:
        from gmodsctl import _dataclass_code
    except ImportError:        # before the generator first ran
        return False
    return getattr(_STDLIB, "__code__", None) is not None \
        and _STDLIB.__code__.co_code == _dataclass_code.STDLIB


def _code() -> dict[str, Callable[..., Any]] | None:
    """The shipped makers by text, or None where they do not apply to this interpreter.
    The texts are a module of their own (`_dataclass_texts`, 370 KB of string constants),
    loaded by the first class that is not replayed: a replayed class needs no text."""
    global _TEXTS
    if not _applies():
        return None
    if _TEXTS is None:
        try:
            from gmodsctl import _dataclass_texts
        except ImportError:    # before the generator first ran: every text is exec'd
            _TEXTS = {}
        else:
            _TEXTS = cast("dict[str, Callable[..., Any]]", _dataclass_texts.CODE)
    return _TEXTS


_TEXTS: dict[str, Callable[..., Any]] | None = None
_CODE = _applies()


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
    if _MADE is not None:
        _MADE.append((name, txt, tuple(locals)))
    code = _code() if _CODE else None
    maker = code.get(txt) if code is not None else None
    if maker is None:
        ns: dict[str, Any] = {}
        exec(txt, globals, ns)
        return ns["__create_fn__"](**locals)
    fn = maker(**locals)
    if globals is not None and "__name__" in globals:
        fn.__module__ = globals["__name__"]    # as a function exec'd in the class's module
    return fn


# ---- the whole class, replayed (session 18) ---------------------------------------------
# With the methods compiled ahead, a class still cost about 0.13 ms: the standard library
# builds every method's text (to look its maker up), and that was 10 ms of a `run` start.
# The generator records, per class, what `_process_class` did: the makers it used, in
# order, and the inputs those texts follow from (the fingerprint below). A class whose
# fingerprint is the recorded one is processed here by the same steps without the texts:
# the fields come from the standard library's own `_get_field` (so ClassVar, InitVar and
# the mutable-default check are its), the methods from the recorded makers with their
# locals, and the slots, `__match_args__`, `__hash__` and abstract methods as
# `_process_class` sets them. Any other class - a changed one, one with dataclass bases
# or options this does not replay, another interpreter (the mirrored functions'
# bytecode is checked) - goes the standard way. tests/test_dataclass.py compares every
# class both ways.

MIRRORED = ("_process_class", "_init_fn", "_field_init", "_field_assign", "_init_param",
            "_repr_fn", "_frozen_get_del_attr", "_cmp_fn", "_hash_fn", "_hash_add",
            "_hash_set_none", "_tuple_str", "_create_fn", "_set_new_attribute",
            "_set_qualname", "_fields_in_init_order", "_get_field", "_add_slots",
            "_is_kw_only", "_is_type", "_recursive_repr", "_is_classvar", "_is_initvar",
            "fields")
"""The standard library's functions whose steps the replay repeats or relies on."""

_OPTIONS = ("init", "repr", "eq", "order", "unsafe_hash", "frozen", "match_args", "kw_only",
            "slots", "weakref_slot")
_DEFAULTS = (True, True, True, False, False, False, True, False, False, False)
_PRESENT = ("__init__", "__repr__", "__eq__", "__lt__", "__le__", "__gt__", "__ge__",
            "__setattr__", "__delattr__", "__match_args__", "__post_init__", "__slots__",
            "__getstate__", "__setstate__", "__weakref__")
_RECORDED: dict[tuple[str, str], Any] | None = None    # the generator's plans
REPLAYED: list[str] = []
"""The classes replayed so far (tests/test_dataclass.py)."""
_MADE: list[tuple[str, str, tuple[str, ...]]] | None = None   # one class's makers, as made


def _plans() -> dict[tuple[str, str], Any] | None:
    """The shipped plans, where the standard library is the one they were recorded on."""
    if not _CODE:
        return None
    from gmodsctl import _dataclass_code

    mirrored = getattr(_dataclass_code, "MIRRORED", None)
    pattern = getattr(getattr(dataclasses, "_MODULE_IDENTIFIER_RE", None), "pattern", None)
    if mirrored is None or pattern != r"^(?:\s*(\w+)\s*\.)?\s*(\w+)":
        return None           # (the names _is_type looks up, read as it reads them)
    for name in MIRRORED:
        code = getattr(getattr(dataclasses, name, None), "__code__", None)
        if code is None or code.co_code != mirrored.get(name):
            return None
    return cast("dict[tuple[str, str], Any]", _dataclass_code.PLANS)


def _fingerprint(cls: type, opts: tuple[Any, ...]
                 ) -> tuple[list[Any], dict[str, Any], tuple[Any, ...]] | None:
    """The class's own fields (as `_get_field` makes them, not yet applied), all its
    fields (its dataclass bases' first, as `_process_class` collects them) and everything
    the texts of its methods follow from; None for what the replay does not take."""
    if opts[3] or opts[4] or opts[7] or opts[9] or not cls.__doc__:
        return None   # (order, unsafe_hash, kw_only, weakref_slot, a __doc__ to be made)
    D: Any = dataclasses
    fields: dict[str, Any] = {}
    bases = frozen_base = False
    for b in cls.__mro__[-1:0:-1]:
        base_fields = getattr(b, D._FIELDS, None)
        if base_fields is not None:
            bases = True
            for f in base_fields.values():
                fields[f.name] = f
            if getattr(b, D._PARAMS).frozen:
                frozen_base = True
    if bases and frozen_base != bool(opts[5]):
        return None          # (the standard library raises its error)
    d = cls.__dict__
    if opts[8] and any(_uses_class_cell(v) for v in d.values()):
        return None    # (see _replay: the class written in the module is left unprocessed)
    own: list[Any] = []
    module = sys.modules.get(cls.__module__)
    names = vars(module) if module is not None else None
    special = _special_test()
    for name, kind in d.get("__annotations__", {}).items():
        if isinstance(kind, str) and names is not None:
            head = D._MODULE_IDENTIFIER_RE.match(kind)    # (a dotted name is looked up
            if head is None or (head.group(1) is None and    # in its module: _get_field)
                                not special(names.get(head.group(2)))):
                own.append(_plain_field(cls, name, kind))    # what _get_field makes
                continue
        if D._is_kw_only(kind, D) or (isinstance(kind, str) and D._is_type(
                kind, cls, D, D.KW_ONLY, D._is_kw_only)):
            return None
        own.append(D._get_field(cls, name, kind, False))
    for f in own:
        fields[f.name] = f
    shape = tuple((f.name, f._field_type.name, f.init, f.repr, f.hash, f.compare,
                   "MISSING" if f.kw_only is D.MISSING else f.kw_only,
                   f.default is D.MISSING, f.default_factory is D.MISSING)
                  for f in fields.values())
    class_hash = d.get("__hash__", D.MISSING)
    explicit = not (class_hash is D.MISSING or (class_hash is None and "__eq__" in d))
    return own, fields, (opts, shape, tuple(n in d for n in _PRESENT), explicit,
                         hasattr(cls, "__post_init__"), bases)


def _uses_class_cell(value: Any) -> bool:
    """Whether a class attribute is a function (a method, a classmethod, a staticmethod,
    a property's accessor) that refers to its class through ``__class__`` (zero-argument
    ``super()`` does)."""
    if isinstance(value, property):
        return any(_uses_class_cell(f) for f in (value.fget, value.fset, value.fdel))
    fn = getattr(value, "__func__", value)
    code = getattr(fn, "__code__", None)
    return isinstance(fn, types.FunctionType) and code is not None \
        and "__class__" in code.co_freevars


def _special_test() -> Callable[[Any], bool]:
    """Whether a value is what `_is_type` looks for when it finds a string annotation's
    first name in the class's module: ClassVar, a ClassVar[...] alias, InitVar (or an
    InitVar[...]) or KW_ONLY. A string annotation whose first name (no ``module.``
    before it) is bound to none of them is a plain field, since `_is_type` looks such a
    name up in the class's module only; with no module to look in, `_get_field` decides
    every field."""
    D: Any = dataclasses
    typing: Any = sys.modules.get("typing")
    class_var = getattr(typing, "ClassVar", None)
    alias = getattr(typing, "_GenericAlias", None)
    kw_only, init_var = D.KW_ONLY, D.InitVar

    def special(v: Any) -> bool:
        return v is kw_only or v is init_var or type(v) is init_var or (
            class_var is not None and (v is class_var or (
                type(v) is alias and getattr(v, "__origin__", None) is class_var)))
    return special


def _plain_field(cls: type, name: str, kind: str) -> Any:
    """`_get_field` for an annotation that names no ClassVar, InitVar or KW_ONLY, with
    kw_only off (its mutable-default error is its own)."""
    D: Any = dataclasses
    default = getattr(cls, name, D.MISSING)
    if isinstance(default, D.Field):
        f = default
    else:
        if isinstance(default, types.MemberDescriptorType):
            default = D.MISSING
        f = D.field(default=default)
    f.name = name
    f.type = kind
    f._field_type = D._FIELD
    if f.kw_only is D.MISSING:
        f.kw_only = False
    if f.default.__class__.__hash__ is None:
        return D._get_field(cls, name, kind, False)     # (it raises)
    return f


def _locals(fields: dict[str, Any], cls: type) -> dict[str, Any]:
    """The makers' locals, by the standard library's names for them: each field's type
    (``_type_<name>``) and default or default factory (``_dflt_<name>``), the class, and
    the constants."""
    M = dataclasses.MISSING
    env = {"cls": cls, **_CONSTANTS}
    for name, f in fields.items():
        env["_type_" + name] = f.type
        env["_dflt_" + name] = f.default if f.default_factory is M else f.default_factory
    return env


_CONSTANTS: dict[str, Any] = {
    "MISSING": dataclasses.MISSING,
    "_HAS_DEFAULT_FACTORY": dataclasses._HAS_DEFAULT_FACTORY,  # type: ignore[attr-defined]
    "__dataclass_builtins_object__": object, "_return_type": None,
    "FrozenInstanceError": dataclasses.FrozenInstanceError}


def _replay(cls: type, opts: tuple[Any, ...], own: list[Any], fields: dict[str, Any],
            makers: tuple[tuple[str, Any, tuple[str, ...]], ...]) -> Any:
    """`_process_class`'s steps for a class of the recorded shape (CPython 3.11).

    A class with slots is made again by `_add_slots` from a copy of its namespace, so its
    steps are taken on that copy (``ns``), and the class is made once from it. The new
    class's namespace has the same entries in the same order as the two steps give it;
    what the class statement made is not set and then copied (each dunder set on a class
    updates its slots: a third of a class's cost here). The class written in the module
    is only read: the standard library processes it too and then leaves it unused, and
    only a method that refers to it (``__class__``, zero-argument ``super()``) could tell
    the difference - such a class is not replayed (`_fingerprint`)."""
    D: Any = dataclasses
    init, repr_, eq, order, unsafe_hash, frozen, match_args, _, slots, weakref_slot = opts
    module = sys.modules.get(cls.__module__)
    ns: dict[str, Any] = dict(cls.__dict__) if slots else {}

    def put(attr: str, value: Any) -> None:
        if slots:
            ns[attr] = value
        else:
            setattr(cls, attr, value)

    def new(attr: str, value: Any) -> bool:     # `_set_new_attribute`
        if attr in (ns if slots else cls.__dict__):
            return True
        D._set_qualname(cls, value)
        put(attr, value)
        return False

    put(D._PARAMS, D._DataclassParams(init, repr_, eq, order, unsafe_hash, frozen))
    annotations = cls.__dict__.get("__annotations__", {})
    for f in own:
        if isinstance(getattr(cls, f.name, None), D.Field):
            if f.default is not D.MISSING:
                put(f.name, f.default)
            elif slots and f.name in ns:
                del ns[f.name]
            else:
                delattr(cls, f.name)    # (or, for an inherited Field, its error)
    for name, value in (ns if slots else cls.__dict__).items():
        if isinstance(value, D.Field) and name not in annotations:
            raise TypeError(f"{name!r} is a field but has no type annotation")
    put(D._FIELDS, fields)
    d = ns if slots else cls.__dict__
    class_hash = d.get("__hash__", D.MISSING)
    explicit = not (class_hash is D.MISSING or (class_hash is None and "__eq__" in d))
    std_init = [f for f in fields.values() if f._field_type in (D._FIELD, D._FIELD_INITVAR)
                and f.init and not f.kw_only]      # (_fields_in_init_order)
    name_of = module.__name__ if module is not None else None
    env = _locals(fields, cls)
    for attr, maker, names in makers:
        fn = maker(**{n: env[n] for n in names})
        if name_of is not None:
            fn.__module__ = name_of
        if attr == "__repr__":
            new(attr, D._recursive_repr(fn))
        elif attr in ("__setattr__", "__delattr__"):
            if new(attr, fn):
                raise TypeError(f"Cannot overwrite attribute {attr} in class {cls.__name__}")
        elif attr == "__hash__":
            put("__hash__", D._set_qualname(cls, fn))
        else:
            new(attr, fn)
    if D._hash_action[bool(unsafe_hash), bool(eq), bool(frozen), explicit] is D._hash_set_none:
        put("__hash__", None)
    if match_args:
        new("__match_args__", tuple(f.name for f in std_init))
    if slots:
        cls = _made_with_slots(cls, ns, fields, frozen, weakref_slot)
    abc.update_abstractmethods(cls)
    return cls


def _made_with_slots(cls: type, ns: dict[str, Any], fields: dict[str, Any], frozen: bool,
                     weakref_slot: bool) -> type:
    """`_add_slots` (CPython 3.11) on the namespace the steps were taken on."""
    D: Any = dataclasses
    if "__slots__" in cls.__dict__:
        raise TypeError(f"{cls.__name__} already specifies __slots__")
    names = tuple(f.name for f in fields.values() if f._field_type is D._FIELD)  # (fields)
    inherited: set[str] = set()
    for base in cls.__mro__[1:-1]:
        inherited.update(D._get_slots(base))
    ns["__slots__"] = tuple(n for n in (*names, *(("__weakref__",) if weakref_slot else ()))
                            if n not in inherited)
    for name in names:
        ns.pop(name, None)
    ns.pop("__dict__", None)
    ns.pop("__weakref__", None)
    qualname = getattr(cls, "__qualname__", None)
    made: type = type(cls)(cls.__name__, cls.__bases__, ns)
    if qualname is not None:
        made.__qualname__ = qualname
    if frozen:
        if "__getstate__" not in ns:
            setattr(made, "__getstate__", D._dataclass_getstate)  # noqa: B010
        if "__setstate__" not in ns:
            setattr(made, "__setstate__", D._dataclass_setstate)  # noqa: B010
    return made


def _process(cls: type, options: dict[str, Any]) -> Any:
    if (not _CODE and _RECORD is None) or _STDLIB is None:
        return dataclasses.dataclass(cls, **options)
    opts = tuple(options.get(k, v) for k, v in zip(_OPTIONS, _DEFAULTS, strict=True))
    plan = _PLANS.get((cls.__module__, cls.__qualname__)) if _PLANS is not None else None
    if plan is not None and _RECORDED is None:
        got = _fingerprint(cls, opts)
        if got is not None and got[2] == plan[0]:
            REPLAYED.append(cls.__qualname__)
            return _replay(cls, opts, got[0], got[1], plan[1])
    global _MADE
    before = _fingerprint(cls, opts) if _RECORDED is not None else None
    vars(dataclasses)["_create_fn"] = _create_fn
    _MADE = [] if before is not None else None
    try:
        out: Any = dataclasses.dataclass(cls, **options)
    finally:
        vars(dataclasses)["_create_fn"] = _STDLIB
    if before is not None and _RECORDED is not None and _MADE is not None:
        _RECORDED[(cls.__module__, cls.__qualname__)] = (before[2], tuple(_MADE))
    _MADE = None
    return out


_PLANS = _plans()


def maker(cls: type[_T]) -> Callable[..., _T]:
    """A constructor of ``cls`` that takes every ``init`` field positionally and sets the
    slots directly: what the dataclass's ``__init__`` does for a frozen slotted class
    (each field through ``object.__setattr__``, an ``init=False`` field to its default,
    then ``__post_init__``), at about half the cost - the fast readers make 40,000
    parameters, triggers and spec goals per 10,000 goals. Where the shipped code does
    not apply, the class itself. tests/test_dataclass.py compares the objects."""
    D: Any = dataclasses
    fields = list(getattr(cls, D._FIELDS, {}).values())
    params = getattr(cls, D._PARAMS, None)
    if params is None or not params.frozen or "__slots__" not in cls.__dict__ or \
            any(f._field_type is not D._FIELD or (not f.init and (
                f.default is D.MISSING or f.default_factory is not D.MISSING))
                for f in fields):
        raise TypeError(f"no direct constructor for {cls.__qualname__}")
    if not _CODE:
        return cls
    from gmodsctl import _dataclass_code

    setters = [vars(cls)[f.name].__set__ for f in fields if f.init]
    extra = tuple((vars(cls)[f.name].__set__, f.default) for f in fields if not f.init)
    made: Any = _dataclass_code.NEW.get(len(setters))
    if made is None:
        return cls
    return cast("Callable[..., _T]", made(object.__new__, cls,
                                         getattr(cls, "__post_init__", None), extra,
                                         *setters))


if TYPE_CHECKING:
    from dataclasses import dataclass as dataclass
else:
    def dataclass(cls=None, /, **options):
        """`dataclasses.dataclass`, with the methods made from the shipped code."""
        if cls is None:
            return lambda c: _process(c, options)
        return _process(cls, options)
