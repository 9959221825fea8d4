"""The expression reader's former home: :mod:`kharitonov_ude.families._expr` (a text-to-polynomial parser that
reads no spec file, so it sits with the families that parse their text through it).  The names stay
importable from here."""

from ..families._expr import (MAX_BITS, MAX_DEGREE, MAX_DIGITS, MAX_LENGTH, MAX_NESTING, MAX_NUMBER_DIGITS,
                              MAX_PARAMETER_DEGREE, MAX_TERMS, MAX_WORK, parse_polynomial)

__all__ = ["MAX_BITS", "MAX_DEGREE", "MAX_DIGITS", "MAX_LENGTH", "MAX_NESTING", "MAX_NUMBER_DIGITS",
           "MAX_PARAMETER_DEGREE", "MAX_TERMS", "MAX_WORK", "parse_polynomial"]
