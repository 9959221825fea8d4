"""The command lines kharitonov-check and kharitonov-paper: thin layers over the public API.

Private: only the names exported by :mod:`kharitonov_ude` are public."""
