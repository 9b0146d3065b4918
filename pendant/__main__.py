import sys

from pendant.cli import main

sys.exit(main())
