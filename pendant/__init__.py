"""The Textual teach pendant."""
