"""The one definition of the instance-model parameter semantics (§5.3.2).

``rules`` states instantiation (Constraint 5.1's sources), modification (Eqs. 5.6, 5.7)
and Constraints 5.2-5.5 once, over an abstract :class:`~algebra.Algebra`. The interpreter
evaluates them on Python values (:class:`~algebra.PyAlgebra`); the verifier evaluates the
very same functions on z3 terms. ``readings`` names the variants (``corrected``,
``literal``, ``flat``) and the seeded bugs the verifier's tests must catch.
"""
