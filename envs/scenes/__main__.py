"""Entry point of ``python -m envs.scenes`` (see :mod:`envs.scenes.cli`)."""

import sys

from envs.scenes.cli import main

sys.exit(main())
