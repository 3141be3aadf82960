"""``python -m vibrobed.cli``: the ``vibrobed`` command."""

import sys

from vibrobed.cli.main import main

sys.exit(main())
