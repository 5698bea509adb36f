"""`python -m system ...`: see `system.cli`."""
import sys

from system.cli import main

sys.exit(main())
