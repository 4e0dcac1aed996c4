"""The dataclass methods compiled ahead (gmodsctl/_dataclass.py) are the standard library's.

Every dataclass of the package is made twice, in two interpreters: once with the shipped code
and once with `exec` (GMODSCTL_DATACLASS_EXEC=1); every method must have the same code,
defaults, annotations, names and module. The shipped module must be what the generator
writes now, and the comparison must catch a method made from the wrong text.
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
from types import CodeType, FunctionType
from typing import Any, ClassVar

import pytest

from gmodsctl import _dataclass
from tests.conftest import ROOT

METHODS = ("__init__", "__repr__", "__eq__", "__hash__", "__setattr__", "__delattr__",
           "__lt__", "__le__", "__gt__", "__ge__")


def code_signature(code: CodeType) -> list[Any]:
    """What a code object does, without where its text stood (file, lines)."""
    consts = [code_signature(c) if isinstance(c, CodeType) else repr(c)
              for c in code.co_consts]
    return [code.co_name, code.co_code.hex(), consts, list(code.co_names),
            list(code.co_varnames), list(code.co_freevars), list(code.co_cellvars),
            code.co_argcount, code.co_kwonlyargcount, code.co_posonlyargcount, code.co_flags]


def method_signature(fn: Any) -> list[Any]:
    inner = getattr(fn, "__wrapped__", fn)     # __repr__ is wrapped by _recursive_repr
    assert isinstance(inner, FunctionType)
    return [code_signature(inner.__code__), repr(inner.__defaults__),
            repr(inner.__kwdefaults__), repr(inner.__annotations__), inner.__qualname__,
            inner.__module__, fn.__module__, fn.__qualname__]


def _r(value: Any) -> str:
    """A repr without addresses (two interpreters are compared)."""
    import re

    return re.sub(r" at 0x[0-9a-f]+", "", repr(value))


def class_state(cls: Any) -> dict[str, Any]:
    """What processing a class left on it, besides the methods' code: its fields, options,
    attributes (and their order in the class's namespace), slots, match args, hash, bases
    and abstract methods."""
    fields = [[f.name, _r(f.type), _r(f.default), _r(f.default_factory), f.init,
               f.repr, f.hash, f.compare, _r(dict(f.metadata)), _r(f.kw_only),
               f._field_type.name]
              for f in cls.__dataclass_fields__.values()]
    attrs: dict[str, Any] = {}
    for k, v in cls.__dict__.items():
        if isinstance(v, FunctionType) or isinstance(getattr(v, "__wrapped__", None),
                                                     FunctionType):
            attrs[k] = ["function", getattr(v, "__qualname__", None),
                        getattr(v, "__module__", None), getattr(v, "__name__", None)]
        elif k in ("__match_args__", "__slots__", "__doc__", "__hash__", "__module__",
                   "__qualname__", "__annotations__"):
            attrs[k] = _r(v)
        else:
            attrs[k] = type(v).__name__
    return {"fields": fields, "params": _r(cls.__dataclass_params__),
            "attrs": attrs, "order": list(cls.__dict__),
            "mro": [c.__qualname__ for c in cls.__mro__],
            "abstract": sorted(getattr(cls, "__abstractmethods__", ())),
            "hash": cls.__hash__ is None, "eq_is_object": cls.__eq__ is object.__eq__}


def package_signatures() -> dict[str, Any]:
    """Every package dataclass's methods, with where each method's code came from."""
    import importlib
    import pkgutil

    import gmodsctl
    out: dict[str, Any] = {}
    for info in sorted(pkgutil.walk_packages(gmodsctl.__path__, "gmodsctl."),
                       key=lambda i: i.name):
        if info.name.endswith("__main__") or info.name in ("gmodsctl._dataclass_code",
                                                           "gmodsctl._dataclass_texts"):
            continue
        module = importlib.import_module(info.name)
        for name, value in sorted(vars(module).items()):
            if not (isinstance(value, type) and dataclasses.is_dataclass(value)
                    and value.__module__ == info.name):
                continue
            out[f"{info.name}.{name}"] = {"signature": class_state(value), "shipped": None}
            for meth in METHODS:
                fn = value.__dict__.get(meth)
                inner = getattr(fn, "__wrapped__", fn)
                if isinstance(inner, FunctionType) and inner.__qualname__.startswith(
                        value.__qualname__ + "."):
                    out[f"{info.name}.{name}.{meth}"] = {
                        "signature": method_signature(fn),
                        "shipped": inner.__code__.co_filename.endswith("_dataclass_code.py")}
    return out


def _signatures(exec_only: bool) -> dict[str, Any]:
    env = {k: v for k, v in os.environ.items() if k != "GMODSCTL_DATACLASS_EXEC"}
    if exec_only:
        env["GMODSCTL_DATACLASS_EXEC"] = "1"
    code = ("import json; from tests.test_dataclass import package_signatures; "
            "print(json.dumps(package_signatures()))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, check=True,
                         capture_output=True, text=True).stdout
    result: dict[str, Any] = json.loads(out)
    return result


@pytest.mark.skipif(not _dataclass._CODE, reason="the shipped code is for CPython 3.11")
def test_every_method_is_the_standard_librarys() -> None:
    shipped, executed = _signatures(exec_only=False), _signatures(exec_only=True)
    assert len(shipped) > 300 and shipped.keys() == executed.keys()
    for key in shipped:
        assert shipped[key]["signature"] == executed[key]["signature"], key
    # and the shortcut was taken: every method came from the shipped module, none from exec
    assert all(s["shipped"] for s in shipped.values() if s["shipped"] is not None)
    assert not any(s["shipped"] for s in executed.values())
    assert sum(s["shipped"] is None for s in shipped.values()) > 90   # the classes compared


@pytest.mark.skipif(not _dataclass._CODE,
                    reason="generated against CPython 3.11's dataclasses")
def test_shipped_module_is_what_the_generator_writes() -> None:
    done = subprocess.run([sys.executable, "scripts/gen_dataclass_code.py", "--check"],
                          cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


@pytest.mark.skipif(not _dataclass._CODE, reason="the shipped code is for CPython 3.11")
def test_a_method_made_from_the_wrong_text_is_caught() -> None:
    """Seeded bug: the maker of one `__eq__` text answering for another's."""
    code = _dataclass._code()
    assert code
    eqs = [t for t in code if " def __eq__(self,other)" in t and "self.name" in t]
    good, other = eqs[0], eqs[1]
    ns: dict[str, Any] = {}
    exec(compile(good, "<string>", "exec", dont_inherit=True), {}, ns)   # as dataclasses does
    reference = code_signature(ns["__create_fn__"]().__code__)
    assert code_signature(code[good]().__code__) == reference
    assert code_signature(code[other]().__code__) != reference


def test_a_class_not_in_the_shipped_code_is_made_by_exec() -> None:
    @_dataclass.dataclass(frozen=True)
    class Unusual:
        zeta_field_nobody_uses: int
        omega_other: tuple[int, ...] = ()

    u = Unusual(1)
    assert u == Unusual(1, ()) and hash(u) == hash(Unusual(1)) and u != Unusual(2)
    assert repr(u) == ("test_a_class_not_in_the_shipped_code_is_made_by_exec.<locals>."
                       "Unusual(zeta_field_nobody_uses=1, omega_other=())")
    with pytest.raises(dataclasses.FrozenInstanceError):
        u.omega_other = (1,)  # type: ignore[misc]
    assert Unusual.__init__.__code__.co_filename == "<string>"
    assert dataclasses.replace(u, omega_other=(3,)).omega_other == (3,)


def test_shipped_classes_behave_as_dataclasses() -> None:
    from gmodsctl.model.span import NO_SPAN
    from gmodsctl.report.diagnostics import Diagnostic, Severity

    assert [f.name for f in dataclasses.fields(Diagnostic)][:3] == ["code", "severity",
                                                                     "message"]
    d = Diagnostic("E001", Severity.ERROR, "m")
    assert d.span == NO_SPAN and d == Diagnostic("E001", Severity.ERROR, "m")
    assert d != dataclasses.replace(d, message="n")
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.message = "x"  # type: ignore[misc]


def test_another_interpreters_create_fn_turns_the_shortcut_off(
        monkeypatch: pytest.MonkeyPatch) -> None:
    def create_fn(name: str, args: Any, body: Any, **kw: Any) -> None:
        return None

    monkeypatch.setattr(_dataclass, "_STDLIB", create_fn)
    assert _dataclass._code() is None
    monkeypatch.setattr(_dataclass, "_STDLIB", None)
    assert _dataclass._code() is None


@pytest.mark.skipif(_dataclass._PLANS is None, reason="recorded on CPython 3.11's dataclasses")
def test_the_package_classes_are_replayed() -> None:
    """Most classes are made by the replay (the rest - a made __doc__, order - the usual
    way); which ones, and that they equal the standard library's, is the test above."""
    code = ("import json; import gmodsctl.cli.run, gmodsctl.check.checkers; "
            "from gmodsctl import _dataclass as D; print(json.dumps(D.REPLAYED))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout
    replayed = json.loads(out)
    assert len(replayed) > 70 and "Diagnostic" in replayed and "SpecGoal" in replayed


@pytest.mark.skipif(_dataclass._PLANS is None, reason="recorded on CPython 3.11's dataclasses")
def test_a_class_changed_since_its_plan_is_made_the_usual_way() -> None:
    """Seeded: a class under a recorded name with other fields (a class edited without
    running the generator) must not be replayed with the recorded makers."""
    assert ("gmodsctl.report.diagnostics", "Diagnostic") in (_dataclass._PLANS or {})
    before = len(_dataclass.REPLAYED)

    class Diagnostic:
        """Not the package's."""

        only: int
        other: str = "x"

    Diagnostic.__module__ = "gmodsctl.report.diagnostics"
    Diagnostic.__qualname__ = "Diagnostic"
    made: Any = _dataclass.dataclass(frozen=True, slots=True)(Diagnostic)
    assert len(_dataclass.REPLAYED) == before
    assert [f.name for f in dataclasses.fields(made)] == ["only", "other"]
    assert made(1) == made(1, "x") and repr(made(2)) == "Diagnostic(only=2, other='x')"
    with pytest.raises(dataclasses.FrozenInstanceError):
        made(1).only = 3


@pytest.mark.skipif(_dataclass._PLANS is None, reason="recorded on CPython 3.11's dataclasses")
def test_a_changed_standard_library_turns_the_replay_off(
        monkeypatch: pytest.MonkeyPatch) -> None:
    def _add_slots(cls: Any, is_frozen: Any, weakref_slot: Any) -> Any:
        return cls

    monkeypatch.setattr(dataclasses, "_add_slots", _add_slots)
    assert _dataclass._plans() is None


_CV = ClassVar
_IV = dataclasses.InitVar


@pytest.mark.skipif(_dataclass._PLANS is None, reason="recorded on CPython 3.11's dataclasses")
def test_plain_fields_are_what_get_field_makes() -> None:
    """The replay reads a string annotation as a plain field without `_is_type` only when
    its first name is bound to nothing `_is_type` looks for: aliases of ClassVar and
    InitVar in the module (here `_CV`, `_IV`) go to `_get_field`, and every field is the
    one `_get_field` makes."""
    class Probe:
        """A probe."""

        a: int
        b: _CV[int] = 1  # type: ignore[valid-type]
        c: _IV[int] = 2  # type: ignore[assignment]
        d: "typing.ClassVar[int]" = 3        # type: ignore[name-defined]  # noqa: UP037, F821
        e: "tuple[int, ...]" = ()            # noqa: UP037
        f: dataclasses.InitVar[int] = 4      # type: ignore[assignment]

    opts = (True, True, True, False, False, True, True, False, True, False)
    got = _dataclass._fingerprint(Probe, opts)
    assert got is not None
    mine = [(f.name, f._field_type.name, f.kw_only, f.default) for f in got[0]]
    theirs = [(f.name, f._field_type.name, f.kw_only, f.default)
              for f in (dataclasses._get_field(Probe, n, t, False)  # type: ignore[attr-defined]
                        for n, t in Probe.__annotations__.items())]
    assert mine == theirs
    assert [k for _, k, _, _ in mine] == ["_FIELD", "_FIELD_CLASSVAR", "_FIELD_INITVAR",
                                           "_FIELD", "_FIELD", "_FIELD_INITVAR"]


def _same_object(a: Any, b: Any) -> None:
    assert type(a) is type(b) and a == b and repr(a) == repr(b) and hash(a) == hash(b)
    for f in dataclasses.fields(a):
        assert getattr(a, f.name) == getattr(b, f.name), f.name
        assert type(getattr(a, f.name)) is type(getattr(b, f.name)), f.name
    assert [getattr(a, s) for s in a.__slots__] == [getattr(b, s) for s in b.__slots__]


def test_a_direct_constructor_makes_what_the_constructor_makes() -> None:
    """`maker` (the fast readers' constructors): every field, the init=False `keys` of a
    spec goal (its __post_init__), hash and repr equal the class's own constructor's."""
    from gmodsctl.model.span import NO_SPAN, Span
    from gmodsctl.model.spec import Param, SpecGoal, Trigger

    sp = Span(3, 4, 3, 9)
    cases: list[tuple[Any, tuple[Any, ...]]] = [
        (Param, ("a", None, sp, (), "string", None)),
        (Param, ("n", ("1", "2"), sp, (("label", "N"),), "int", (0.0, 5.0))),
        (Trigger, ("e", ("k",), "S", "T", True, sp, sp, sp, (), sp, (sp,))),
        (Trigger, ("e", (), "S", "T", False, sp, NO_SPAN, sp, (("m", "x"),), sp, ())),
        (SpecGoal, ("G", (Param("x"), Param("y")), "and", "P", ("A", "B"), sp, ())),
        (SpecGoal, ("L", (), None, None, (), sp, ())),
    ]
    for cls, args in cases:
        made = _dataclass.maker(cls)
        if _dataclass._CODE:
            assert made is not cls
        _same_object(made(*args), cls(*args))
    assert _dataclass.maker(SpecGoal)("G", (Param("x"),), None, None, (), sp, ()).keys == ("x",)
    with pytest.raises(TypeError):
        _dataclass.maker(dataclasses.make_dataclass("Open", [("x", int)]))  # not frozen


def test_without_the_shipped_code_the_direct_constructor_is_the_class(
        monkeypatch: pytest.MonkeyPatch) -> None:
    from gmodsctl.model.spec import Param

    monkeypatch.setattr(_dataclass, "_CODE", False)
    assert _dataclass.maker(Param) is Param


@pytest.mark.skipif(_dataclass._PLANS is None, reason="recorded on CPython 3.11's dataclasses")
def test_a_slotted_class_whose_methods_refer_to_it_is_not_replayed() -> None:
    """The one-step replay of a class with slots leaves the class written in the module
    unprocessed (the standard library processes it, then leaves it unused): a method that
    refers to that class (`__class__`, zero-argument `super()`) could tell, so such a
    class goes the standard way."""
    opts = tuple(dict(zip(_dataclass._OPTIONS, _dataclass._DEFAULTS, strict=True),
                      frozen=True, slots=True).values())

    class Plain:
        """Plain."""

        a: int

        def twice(self) -> int:
            return 2 * self.a

    class Refers:
        """Refers."""

        a: int

        def name(self) -> Any:
            return __class__.__name__  # type: ignore[name-defined]

    class ViaProperty:
        """ViaProperty."""

        a: int

        @property
        def parent(self) -> Any:
            return super().__repr__

    class ViaClassmethod:
        """ViaClassmethod."""

        a: int

        @classmethod
        def make(cls) -> Any:
            return super().__new__

    assert _dataclass._fingerprint(Plain, opts) is not None
    for cls in (Refers, ViaProperty, ViaClassmethod):
        assert _dataclass._fingerprint(cls, opts) is None, cls.__name__
    no_slots = (*opts[:8], False, opts[9])
    assert _dataclass._fingerprint(Refers, no_slots) is not None   # made in place: no issue
