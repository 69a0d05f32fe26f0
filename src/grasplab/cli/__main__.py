"""``python -m grasplab.cli``: the ``grasplab`` command."""

import sys

from grasplab.cli import main

sys.exit(main())
