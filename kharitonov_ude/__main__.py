"""``python -m kharitonov_ude`` is ``kharitonov-check``."""

import sys

from .cli._cli import main

sys.exit(main())
