"""``python -m manipulability`` runs the ``manip`` command line."""

import sys

from .cli import main

sys.exit(main())
