"""The language-server client every end-to-end test talks through: ``gmodsctl lsp`` over
stdio (pytest-lsp)."""

from __future__ import annotations

import sys
from collections.abc import AsyncIterator

import pytest_lsp
from lsprotocol import types as L
from pytest_lsp import ClientServerConfig, LanguageClient


@pytest_lsp.fixture(config=ClientServerConfig(  # type: ignore[untyped-decorator]
    server_command=[sys.executable, "-m", "gmodsctl.cli", "lsp"]))
async def client(lsp_client: LanguageClient) -> AsyncIterator[None]:
    await lsp_client.initialize_session(L.InitializeParams(
        capabilities=L.ClientCapabilities(), root_uri=None))
    yield
    await lsp_client.shutdown_session()
