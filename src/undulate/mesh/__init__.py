"""mesh layer of undulate."""
