"""`python -m vibrodrive.paper.fang_xu_2012`: the whole reproduction (see pipeline)."""
import sys

from .pipeline import main

sys.exit(main())
