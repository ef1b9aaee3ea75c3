"""Allow ``python -m polydactyl``."""

import sys

from .cli import main

sys.exit(main())
