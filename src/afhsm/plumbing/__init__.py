"""Plumbing: the command line's shared helpers, atomic file I/O, strict YAML, the schema's
defaults, table readers, environment variables, the code hash and the gain-rule table.

The lowest layer: it imports nothing else of afhsm."""
