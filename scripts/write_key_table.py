"""Write the scenario keys' table into docs/scenario-keys.md, between its markers, from the keys' one
declaration (:data:`vs_lines.config.scenario.SCHEMA`, rendered by :func:`vs_lines.config.key_table.key_table`).

    python scripts/write_key_table.py            # write the table
    python scripts/write_key_table.py --check    # exit 1 if the docs' table is not the declarations'
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from vs_lines.config.key_table import key_table
from vs_lines.config.scenario import SCHEMA
from vs_lines.io.provenance import between_markers
from vs_lines.io.write import write_text

DOC = Path(__file__).resolve().parents[1] / "docs" / "scenario-keys.md"
#: The table lies between these lines (written here, never by hand).
BEGIN, END = "<!-- keys: written by scripts/write_key_table.py -->", "<!-- /keys -->"


def with_table(text: str, source: str = str(DOC)) -> str:
    """``text`` (the docs page) with the declarations' table between its markers."""
    return between_markers(text, BEGIN, END, key_table(SCHEMA), source)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--doc", type=Path, default=DOC, help="the page to write into (default: %(default)s)")
    parser.add_argument("--check", action="store_true", help="exit 1 if the page's table differs from the "
                        "declarations'; write nothing")
    args = parser.parse_args()
    text = args.doc.read_text(encoding="utf-8")
    written = with_table(text, str(args.doc))
    if args.check:
        if written != text:
            print(f"{args.doc}: its key table is not the declarations' (vs_lines/config/scenario.py SCHEMA); run "
                  "scripts/write_key_table.py", file=sys.stderr)
            return 1
        return 0
    if written != text:
        write_text(args.doc, written)
    return 0


if __name__ == "__main__":
    sys.exit(main())
