"""``python -m jampin`` runs the ``jampin`` command."""

import sys

from jampin.cli.main import main

sys.exit(main())
