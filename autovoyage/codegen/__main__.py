"""``python -m autovoyage.codegen``: the same as ``autovoyage codegen``."""

import sys

from autovoyage.cli import main

sys.exit(main(["codegen", *sys.argv[1:]]))
