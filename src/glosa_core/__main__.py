"""``python -m glosa_core``: the command line."""

import sys

from glosa_core.cli import main

sys.exit(main())
