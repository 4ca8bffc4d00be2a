"""`python -m vibrodrive.cli`: the same as the `vibrodrive` command."""
import sys

from . import main

sys.exit(main())
