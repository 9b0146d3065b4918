"""Robot programs: text -> AST with source positions -> checked program -> interpreter."""
