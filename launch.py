"""Start the browser workbench with the default model and scenario: ``python launch.py``.

Takes the same flags as ``workbench serve`` (--host, --port, --model, --course, --scenario,
--max-sessions, --shared, --scenario-file).
"""

from __future__ import annotations

import sys

from workbench.cli.main import main

if __name__ == "__main__":
    sys.exit(main(["serve", *sys.argv[1:]]))
