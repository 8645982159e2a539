"""``python -m experiments.cli``: the ``firenav`` command."""
import sys

from experiments.cli import main

sys.exit(main())
