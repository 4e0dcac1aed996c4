"""How the engine makes and checks parameter values: the one extension point through
which the verifier runs this same engine on symbolic values (verifier/bmc.py). The
interpreter uses :data:`CONCRETE`; nothing else in the runtime knows about the verifier."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol

from gmodsctl.model import Model
from gmodsctl.model.types import problem


class ValueDomain(Protocol):
    symbolic: bool
    """True when values are terms: negative triggers cannot match on them by equality
    (the BMC's menu does not fire them)."""

    def fresh(self, spec: str, key: str, n: int) -> Any:
        """A value for a key with no source (only a model breaking C5.1 needs one), the
        n-th of the execution path; None: the engine's own fresh string."""
        ...

    def check(self, model: Model, spec: str, values: Mapping[str, Any]) -> str | None:
        """Why ``values`` for ``spec`` are refused (a key's finite domain), or None."""
        ...


class Concrete:
    """Strings, checked against each key's finite domain."""

    symbolic = False

    def fresh(self, spec: str, key: str, n: int) -> Any:
        return None

    def check(self, model: Model, spec: str, values: Mapping[str, Any]) -> str | None:
        g = model.goal(spec)
        if not g.checked_params:
            return None        # most goals have no domain or type: nothing to look up
        for k, v in values.items():
            p = g.param(k)
            if p is not None and (p.domain is not None or p.type != "string"):
                why = problem(p, v)
                if why is not None and p.type == "string":
                    return (f"value {v!r} for {spec}.{k} is outside its domain "
                            f"{{{', '.join(repr(x) for x in p.domain or ())}}}")
                if why is not None:
                    return f"value {v!r} for {spec}.{k}: {why}"
        return None


CONCRETE: ValueDomain = Concrete()
