import sys

from halfcar.cli.main import main

sys.exit(main())
