"""Reproductions of the thesis's evaluations (chapter 4, §5.3.1.1)."""
