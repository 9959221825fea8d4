"""``python -m kharitonov_ude`` is ``kharitonov-check``."""

import sys

try:
    from .cli._cli import main
except KeyboardInterrupt:  # Ctrl-C while the modules load: as during the run, one line and 130
    print("kharitonov-check: interrupted", file=sys.stderr)
    sys.exit(130)

sys.exit(main())
