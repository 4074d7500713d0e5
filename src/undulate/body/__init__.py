"""body layer of undulate."""
