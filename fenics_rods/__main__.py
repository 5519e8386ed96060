"""python -m fenics_rods -> the fenics-rods command."""

import sys

from fenics_rods.cli import main

sys.exit(main())
