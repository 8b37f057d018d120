"""``python -m pipeline ...`` is the same as the ``pipeline`` console script."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
