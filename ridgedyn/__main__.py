import sys

from ridgedyn.cli import main

sys.exit(main())
