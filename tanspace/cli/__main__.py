"""``python -m tanspace.cli``: the ``tanspace`` command."""

from tanspace.cli import main

raise SystemExit(main())
