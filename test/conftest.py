import os
import sys

from hypothesis import settings

# Tests import the package from the source tree unless the catkin devel
# space already put it on the path.
_SRC = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src")
if _SRC not in sys.path:
    sys.path.insert(0, _SRC)

# Seeded: every run tries the same examples, and leaves no database behind.
settings.register_profile("seeded", derandomize=True, deadline=None,
                          database=None, max_examples=200)
settings.load_profile("seeded")
