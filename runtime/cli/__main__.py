"""`python -m proactive_hri ARGS` is `proactive ARGS`."""

import sys

from .main import main

sys.exit(main())
