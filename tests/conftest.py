import os

from hypothesis import settings

# CI runs on a small shared machine: bounded examples, no deadlines (timings are not tests).
# HYPOTHESIS_PROFILE=ci (set by .ci/run) derandomises: the same examples on every run, so a
# CI failure is reproducible; locally the default profile explores new examples each run.
settings.register_profile("default", max_examples=60, deadline=None, derandomize=False)  # explicit: hypothesis derandomises by default when CI is set
settings.register_profile("ci", max_examples=60, deadline=None, derandomize=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if os.environ.get("CI") else "default"))
