"""Repository-wide pytest setup, shared by tests/ and the doctests of kharitonov_ude/.

Pictures are drawn with the non-interactive Agg backend: collecting the doctests imports
every module, and no test may open a window.
"""

import os

os.environ.setdefault("MPLBACKEND", "Agg")
