"""Shared test configuration: the hypothesis profiles.

``ci`` (the default) is derandomized, so every run draws the same examples and a failure
reproduces on any machine; ``dev`` draws fresh examples each run
(``HYPOTHESIS_PROFILE=dev python -m pytest``).  No deadline in either: the first call of a
test pays for building the parser, and shared CI machines are noisy.
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci",
    deadline=None,
    derandomize=True,
    database=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "dev",
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
