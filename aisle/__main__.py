"""`python -m aisle`: the same as the `aisle` console script."""

import sys

from aisle.cli import main

sys.exit(main())
