"""The CzM organization at run time: goodness (Def. 4.12, Constraint 4.13), PMFs
(Def. 4.1) and OMACS rcf (Eq. 3.1), evaluated from the model's expression AST."""
