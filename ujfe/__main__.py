import sys

from ujfe.cli import main

sys.exit(main())
