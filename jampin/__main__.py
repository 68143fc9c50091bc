"""``python -m jampin`` runs the ``jampin`` command."""

import sys

from .cli import main

sys.exit(main())
