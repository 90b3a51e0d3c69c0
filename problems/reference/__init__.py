"""The continuous global reference t_ref: shortest paths on a terrain graph, their corridors, the
free-polyline polish, zones in the graph, and the content-keyed cache."""
