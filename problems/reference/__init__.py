"""The continuous reference t_ref: shortest paths on a terrain graph, their corridors, the free-polyline polish,
zones in the graph, the continuous feasibility check, and the content-keyed cache."""

REFERENCE_VERSION = "6"     # the reference method's version: in every reference's cache key, and zone placements'
