"""MoCap Studio: averaged full-body templates from repeated motion-capture recordings."""

__version__ = "0.1.0"
