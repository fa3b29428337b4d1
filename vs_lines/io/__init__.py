"""Every file the program writes goes through here: where it may go (:mod:`.targets`), how it is written
(:mod:`.write`: atomic replace of a regular file, in place for a device or a FIFO), the sweeps' locked results
file (:mod:`.results`) and strict JSON (:mod:`.strict_json`); and the text files it reads whole
(:mod:`.read`: there and UTF-8, or the caller's error).

Standard library only, so that every room may use it.
"""

from vs_lines.io.read import read_text
from vs_lines.io.results import ResultsFile
from vs_lines.io.strict_json import dumps, strict
from vs_lines.io.targets import check_distinct, check_folder, check_output
from vs_lines.io.write import write_bytes, write_json, write_text

__all__ = ["ResultsFile", "check_distinct", "check_folder", "check_output", "dumps", "read_text", "strict",
           "write_bytes", "write_json", "write_text"]
