"""Phase 3a: ``gmodsctl check``. The rules are registered in :mod:`.checkers`
(``check_model``); this package file imports nothing, so that ``check`` on an unchanged
file (:mod:`.cache`) starts without loading the parser or the rules."""
