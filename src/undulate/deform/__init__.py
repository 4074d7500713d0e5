"""deform layer of undulate."""
