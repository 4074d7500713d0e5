"""outputs layer of undulate."""
