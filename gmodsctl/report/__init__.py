"""Phase 4: results as values, and renderers that turn them into text/JSON/SARIF/GitHub."""
