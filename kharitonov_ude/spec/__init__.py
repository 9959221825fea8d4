"""Spec files (TOML): parsing, validation and the built-in examples.

Private: only the names exported by :mod:`kharitonov_ude` are public."""
