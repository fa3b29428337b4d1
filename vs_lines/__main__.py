"""``python -m vs_lines``: the same program as the ``vs-lines`` console script."""

import sys

from vs_lines.cli import main

if __name__ == "__main__":
    sys.exit(main())
