"""A bent body's midline in its bend plane: plane cuts, the curve and its map, the search."""
