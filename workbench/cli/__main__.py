"""``python -m workbench.cli``: the command line."""
import sys

from . import main

sys.exit(main())
