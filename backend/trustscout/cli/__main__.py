"""``python -m trustscout.cli`` runs the ``trustscout`` command."""

from trustscout.cli import main

raise SystemExit(main())
