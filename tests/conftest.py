"""Test-wide settings: hypothesis draws fixed examples on CI, fresh ones elsewhere.

CI runs with ``CI=true``; there a property test must give the same verdict on every run, so
the examples are derived from the test itself (``derandomize``). Local runs keep exploring new
examples (and hypothesis's database replays any failure found).
"""

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, deadline=None)
if os.environ.get("CI"):
    settings.load_profile("ci")
