"""Phase 1: text -> :class:`gmodsctl.model.Model` (lark LALR, embedded transformer)."""

from gmodsctl.parse.errors import ParseFailure, TooDeep
from gmodsctl.parse.gmods import parse_model, parse_model_file

__all__ = ["ParseFailure", "TooDeep", "parse_model", "parse_model_file"]
