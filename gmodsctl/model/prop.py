"""The modeller's own properties (docs/properties.md): state predicates over the instance
model under ``always``/``never``/``possible``, and ``robust`` organization properties."""

from __future__ import annotations

from typing import Literal

from gmodsctl._dataclass import dataclass
from gmodsctl.model.expr import Expr
from gmodsctl.model.span import Meta, Span, meta_get, span_field

PropertyKind = Literal["always", "never", "possible", "robust", "eventually", "leadsto"]

FAIRNESS = ("leaf", "event", "no")
"""What a liveness property assumes of the environment (docs/properties.md, "Liveness"):
``leaf`` - an active leaf does not stay active forever (it is achieved, failed or
removed); ``event`` - an event an active instance can raise continuously is eventually
raised by it; ``no`` - nothing."""


@dataclass(frozen=True, slots=True)
class Property:
    """``property NAME : always P`` (and never, possible), or ``robust against loss of N
    agents`` / ``of capability C``.

    ``lose_agents``/``lose_capability`` are set only for ``robust``."""

    name: str
    kind: PropertyKind
    body: Expr | None = None
    lose_agents: int | None = None
    lose_capability: str | None = None
    span: Span = span_field()
    name_span: Span = span_field()
    detail_span: Span = span_field()
    meta: Meta = ()
    assuming: tuple[str, ...] = ()
    """``property ... assuming L1, L2``: the lemmas its unbounded proof may use (none
    named: every lemma of the model)."""
    fairness: str | None = None
    """Liveness only: ``leaf`` (the default), ``event`` or ``no`` (FAIRNESS)."""
    lemma: bool = False
    """``lemma NAME : always Q``: proved like a property, then assumed by the unbounded
    proofs of the others (never when it is not proved; docs/properties.md)."""

    @property
    def live(self) -> bool:
        """``eventually P`` or ``P leads to Q`` (a liveness property)."""
        return self.kind in ("eventually", "leadsto")

    @property
    def fair(self) -> str:
        return self.fairness or "leaf"

    @property
    def expected(self) -> str | None:
        """``@expect("violated")``: a documented failing property (its verdict is shown
        but does not fail ``verify``). The other annotation with a meaning is a goal's
        ``@omacs("relay")`` (Eq. 4.29's relay tasks)."""
        return meta_get(self.meta, "expect")
