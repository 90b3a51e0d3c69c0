"""An independent check of keep-out intrusion: the polyline sampled densely."""
import numpy as np


def dense_violation(problem, y, zones, samples=20001):
    """Independent check: the polyline sampled densely, each sample's intrusion into each zone."""
    nodes = np.vstack((problem.start, np.column_stack((problem.x_nodes, y)), problem.goal))
    t = np.linspace(0.0, 1.0, samples)[:, None]
    points = np.vstack([a + t * (b - a) for a, b in zip(nodes[:-1], nodes[1:])])
    worst = 0.0
    for zone in zones:
        if "circle" in zone:
            cx, cy, r = zone["circle"]
            worst = max(worst, r - np.hypot(points[:, 0] - cx, points[:, 1] - cy).min())
        else:
            v = np.array(zone["polygon"], float)
            edges = np.roll(v, -1, axis=0) - v
            sign = 1.0 if np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]) > 0 else -1.0
            normals = sign * np.column_stack((edges[:, 1], -edges[:, 0])) / np.hypot(*edges.T)[:, None]
            depth = (np.einsum("ij,ij->i", normals, v)[None, :] - points @ normals.T).min(axis=1)
            worst = max(worst, depth.max())
    return max(worst, 0.0)
