"""The language server (``gmodsctl lsp``): analyses of open documents, and the protocol."""
