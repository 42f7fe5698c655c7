import sys

from uavdaa.cli.main import main

sys.exit(main())
