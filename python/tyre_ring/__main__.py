"""``python -m tyre_ring`` is the ``tyre-ring`` command."""

import sys

from .cli import main

sys.exit(main())
