"""The toolkit's version, in a module of its own so that any layer can record it (provenance)
without importing the package root."""

__version__ = "0.1.0"
