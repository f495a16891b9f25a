"""``python -m dq_fk``: the dq-fk command."""

import sys

from .cli import main

sys.exit(main())
