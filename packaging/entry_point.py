# Entry script of the built application: the same `main` as the `mocap-studio` console script.
import multiprocessing
import sys

from mocap_studio.cli.main import main

if __name__ == "__main__":
    # `average --jobs N` starts worker processes with spawn: in a frozen application they run this
    # executable again, and freeze_support (PyInstaller's, on every platform) makes them workers
    multiprocessing.freeze_support()
    sys.exit(main())
