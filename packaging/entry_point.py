# Entry script of the built application: the same `main` as the `mocap-studio` console script.
import sys

from mocap_studio.cli.main import main

if __name__ == "__main__":
    sys.exit(main())
