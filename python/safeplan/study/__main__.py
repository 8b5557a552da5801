"""`python -m safeplan.study ...` runs the study command line."""

import sys

from .cli import main

sys.exit(main())
