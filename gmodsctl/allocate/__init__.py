"""Phase 3d: task allocation (chapter 4, appendix D). Algorithms share one interface:
they take the unassigned active leaf goals, the agents and the current assignments and
return new assignments. All randomness comes from the seed."""

from gmodsctl.allocate.base import ALGORITHMS, Problem, Proposal, allocate

__all__ = ["ALGORITHMS", "Problem", "Proposal", "allocate"]
