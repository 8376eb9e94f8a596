import sys

from rvelab.cli import main

sys.exit(main())
