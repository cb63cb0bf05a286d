"""``python -m qcar``: the qcar command line."""

import sys

from qcar.cli import main

sys.exit(main())
