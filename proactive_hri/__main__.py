"""`python -m proactive_hri ARGS` is `proactive ARGS`."""

import sys

from proactive_hri.runtime.cli.main import main

sys.exit(main())
