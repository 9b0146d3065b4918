"""The wire: the vocabulary both ends of a connection share, below the kernel and the service.

``registry`` (the command table: every command once, API and internal, with its side, schema,
handler and doc), ``jsonrpc`` (JSON-RPC 2.0 lines), ``snapshot`` (the ``state`` snapshot
rendered from the kernel's raw state), ``event_inbox``, ``client`` and its generated
``client_commands`` (the socket client), ``tokens``; ``api_doc`` generates docs/api.md's command
table and ``client_commands`` from the table. Nothing here imports the kernel or the service.
"""
