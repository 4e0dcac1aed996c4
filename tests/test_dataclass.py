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
from typing import Any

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


def package_signatures() -> dict[str, Any]:
    """Every package dataclass's methods, with where each method's code came from."""
    import importlib
    import pkgutil

    import gmodsctl
    out: dict[str, Any] = {}
    for info in sorted(pkgutil.walk_packages(gmodsctl.__path__, "gmodsctl."),
                       key=lambda i: i.name):
        if info.name.endswith("__main__") or info.name == "gmodsctl._dataclass_code":
            continue
        module = importlib.import_module(info.name)
        for name, value in sorted(vars(module).items()):
            if not (isinstance(value, type) and dataclasses.is_dataclass(value)
                    and value.__module__ == info.name):
                continue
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


@pytest.mark.skipif(_dataclass._CODE is None, reason="the shipped code is for CPython 3.11")
def test_every_method_is_the_standard_librarys() -> None:
    shipped, executed = _signatures(exec_only=False), _signatures(exec_only=True)
    assert len(shipped) > 300 and shipped.keys() == executed.keys()
    for key in shipped:
        assert shipped[key]["signature"] == executed[key]["signature"], key
    # and the shortcut was taken: every method came from the shipped module, none from exec
    assert all(s["shipped"] for s in shipped.values())
    assert not any(s["shipped"] for s in executed.values())


@pytest.mark.skipif(_dataclass._CODE is None,
                    reason="generated against CPython 3.11's dataclasses")
def test_shipped_module_is_what_the_generator_writes() -> None:
    done = subprocess.run([sys.executable, "scripts/gen_dataclass_code.py", "--check"],
                          cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


@pytest.mark.skipif(_dataclass._CODE is None, reason="the shipped code is for CPython 3.11")
def test_a_method_made_from_the_wrong_text_is_caught() -> None:
    """Seeded bug: the maker of one `__eq__` text answering for another's."""
    code = _dataclass._CODE
    assert code is not None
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
