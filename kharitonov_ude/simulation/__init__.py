"""Time-domain UDE and TDC controllers and the paper's examples.

Private: only the names exported by :mod:`kharitonov_ude` are public."""
