"""``python -m asv_gym`` is the ``asv-gym`` command."""

from asv_gym.cli import main

raise SystemExit(main())
