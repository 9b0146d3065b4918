"""The wire: what both ends of a connection share, and the ends themselves.

Service side to kernel: ``kernel_port`` (the kernel in this process, or in its own behind a
pipe) and ``snapshot`` (the raw state the kernel captures, rendered on the service side).
Pendant to service side: ``jsonrpc`` (JSON-RPC 2.0 lines), ``registry`` (every command once:
name, side, arguments, doc), ``client`` (the socket client), ``tokens``; ``api_doc`` renders
docs/api.md's command table from the registry.
"""
