"""Phase 1: text -> :class:`gmodsctl.model.Model` (lark LALR, embedded transformer)."""

from gmodsctl.parse.errors import LimitExceeded, ParseFailure, TooDeep
from gmodsctl.parse.gmods import parse_model, parse_model_file

__all__ = ["LimitExceeded", "ParseFailure", "TooDeep", "parse_model", "parse_model_file"]
