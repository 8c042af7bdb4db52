"""Occupancy grids rasterized from the building, and metric planning on them."""
