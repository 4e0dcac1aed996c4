// The client: starts `gmodsctl lsp` (stdio) for .gmods and .trace files. Everything the
// editor shows comes from the server; this file only starts and stops it.
"use strict";
const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration("gmodsctl").get("path") || "gmodsctl";
  const server = { command, args: ["lsp"] };
  client = new LanguageClient(
    "gmodsctl",
    "gmodsctl",
    { run: server, debug: server },
    {
      documentSelector: [
        { scheme: "file", language: "gmods" },
        { scheme: "file", language: "gmods-trace" },
      ],
    },
  );
  context.subscriptions.push({ dispose: () => client && client.stop() });
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
