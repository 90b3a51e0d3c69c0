"""Terrains: the height grid and its bicubic spline, and the sources that build one
(seeded gaussian and crater maps, DEM files, GeoTIFF, the registry of named builders)."""
