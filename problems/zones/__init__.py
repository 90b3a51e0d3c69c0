"""Keep-out zones: circles and convex polygons as constraints on the whole polyline, and seeded
placements that make them bind."""
