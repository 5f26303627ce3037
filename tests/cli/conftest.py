"""The command-line tests' shared fixture: a small dataset on disk."""

from support.cli_support import dataset  # noqa: F401 -- a fixture
