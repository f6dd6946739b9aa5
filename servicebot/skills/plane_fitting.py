"""The support surface by RANSAC, and the objects standing on it by Euclidean clustering.

A table seen by a depth camera is most of the points of the cloud and they lie on one plane
``n . p + d = 0`` (unit normal ``n``). Objects, the floor beyond the table edge and depth noise are
*outliers* to that plane, so a least-squares fit over all points would be dragged off. RANSAC (random sample
consensus) instead:

1. draws 3 random points, which define a candidate plane;
2. counts the *inliers*, points closer to it than ``threshold``;
3. repeats and keeps the candidate with most inliers;
4. refits the winner by least squares on its inliers: the normal is the direction of least variance of the
   inlier points (the last right-singular vector of the centred points), which averages the noise out.

The number of iterations needed to draw one all-inlier sample with probability ``p`` when a fraction ``w`` of
the points are inliers is ``log(1 - p) / log(1 - w^3)``: 35 iterations for w = 0.5, p = 0.99.

With the plane known, the object points are those *above* it (signed distance between a minimum, to skip
the plane's own noise, and a maximum height). They are grouped by Euclidean clustering: two points belong
to the same object when a chain of points each closer than ``tolerance`` to the next joins them. To stay
fast on dense clouds the points are first binned into voxels of side ``tolerance``; occupied voxels that
touch (26-neighbourhood) form one cluster, found as connected components of the voxel graph with a KD-tree
(``scipy.spatial.cKDTree``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree


@dataclass(frozen=True)
class Plane:
    """The plane ``normal . p + offset = 0`` with a unit ``normal``; signed distance is positive on its side."""

    normal: np.ndarray
    offset: float

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        return np.asarray(points, dtype=float) @ self.normal + self.offset

    def flipped(self) -> "Plane":
        return Plane(-self.normal, -self.offset)

    def oriented_towards(self, point: np.ndarray) -> "Plane":
        """The same plane with its normal pointing to the side ``point`` is on (e.g. the camera at the origin)."""
        return self if self.signed_distance(point) >= 0 else self.flipped()

    def project(self, points: np.ndarray) -> np.ndarray:
        """Closest points on the plane."""
        points = np.asarray(points, dtype=float)
        return points - np.outer(self.signed_distance(points), self.normal).reshape(points.shape)


def fit_plane_least_squares(points: np.ndarray) -> Plane:
    """Total least squares plane through (N >= 3, 3) points: the centroid and the least-variance direction."""
    points = np.asarray(points, dtype=float)
    if len(points) < 3:
        raise ValueError("a plane needs at least 3 points")
    centroid = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centroid, full_matrices=False)
    normal = vt[-1] / np.linalg.norm(vt[-1])
    return Plane(normal, float(-normal @ centroid))


def ransac_iterations(inlier_fraction: float, success: float = 0.99, sample_size: int = 3) -> int:
    """Iterations for one all-inlier sample with probability ``success``."""
    w = min(max(inlier_fraction, 1e-6), 1 - 1e-9)
    return int(np.ceil(np.log(1 - success) / np.log(1 - w ** sample_size)))


def ransac_plane(points: np.ndarray, rng: np.random.Generator | int | None = 0, threshold: float = 0.01,
                 iterations: int = 200, score_sample: int = 4000,
                 toward: np.ndarray | None = np.zeros(3)) -> tuple[Plane, np.ndarray]:
    """RANSAC plane of (N, 3) points, refit by least squares: returns the plane and the inlier mask (N,).

    Candidates are scored on a random subset of ``score_sample`` points (enough to rank them), the winner's
    inliers are then taken over all points and refit, twice, so the final inliers match the final plane.
    ``toward``: orient the normal to the side of this point (default the camera at the origin; None keeps
    the sign from the fit). Same ``rng`` seed, same plane.
    """
    rng = np.random.default_rng(rng)
    points = np.asarray(points, dtype=float)
    if len(points) < 3:
        raise ValueError("RANSAC needs at least 3 points")
    scored = points if len(points) <= score_sample else points[rng.choice(len(points), score_sample, replace=False)]

    # All candidate planes at once: normals of the triangles of random triples.
    triples = rng.integers(0, len(points), size=(iterations, 3))
    a, b, c = points[triples[:, 0]], points[triples[:, 1]], points[triples[:, 2]]
    normals = np.cross(b - a, c - a)
    lengths = np.linalg.norm(normals, axis=1)
    valid = lengths > 1e-9  # collinear or repeated samples define no plane
    if not valid.any():
        raise ValueError("all RANSAC samples were degenerate (collinear points)")
    normals = normals[valid] / lengths[valid, None]
    offsets = -np.einsum("ij,ij->i", normals, a[valid])
    counts = (np.abs(scored @ normals.T + offsets) < threshold).sum(axis=0)
    best = int(np.argmax(counts))
    plane = Plane(normals[best], float(offsets[best]))

    for _ in range(2):
        inliers = np.abs(plane.signed_distance(points)) < threshold
        if inliers.sum() < 3:
            break
        plane = fit_plane_least_squares(points[inliers])
    inliers = np.abs(plane.signed_distance(points)) < threshold
    if toward is not None:
        plane = plane.oriented_towards(np.asarray(toward, dtype=float))
    return plane, inliers


def points_above_plane(points: np.ndarray, plane: Plane, min_height: float = 0.01,
                       max_height: float = 0.5) -> np.ndarray:
    """Mask of points on the normal's side of ``plane`` between ``min_height`` and ``max_height`` metres."""
    height = plane.signed_distance(points)
    return (height > min_height) & (height < max_height)


def euclidean_clusters(points: np.ndarray, tolerance: float = 0.02, min_points: int = 30,
                       max_points: int | None = None) -> list[np.ndarray]:
    """Group (N, 3) points into clusters joined by gaps below about ``tolerance``: index arrays, largest first.

    Points share a voxel of side ``tolerance``; voxels touching by a face, edge or corner are neighbours.
    Clusters with fewer than ``min_points`` points (or more than ``max_points``) are dropped.
    """
    points = np.asarray(points, dtype=float)
    if len(points) == 0:
        return []
    keys = np.floor(points / tolerance).astype(np.int64)
    voxels, point_voxel = np.unique(keys, axis=0, return_inverse=True)
    point_voxel = point_voxel.ravel()
    tree = cKDTree(voxels)
    pairs = tree.query_pairs(r=np.sqrt(3) + 1e-6, output_type="ndarray")  # 26-neighbourhood in voxel units
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(voxels), len(voxels)))
    _, voxel_label = connected_components(graph, directed=False)
    point_label = voxel_label[point_voxel]
    clusters = []
    for label in np.unique(point_label):
        members = np.flatnonzero(point_label == label)
        if len(members) >= min_points and (max_points is None or len(members) <= max_points):
            clusters.append(members)
    clusters.sort(key=len, reverse=True)
    return clusters


@dataclass(frozen=True)
class TabletopScene:
    """The support plane, its inlier mask, and the clusters of points above it (indices into the input)."""

    plane: Plane
    plane_inliers: np.ndarray
    clusters: list[np.ndarray]


def segment_tabletop(points: np.ndarray, rng: np.random.Generator | int | None = 0, threshold: float = 0.01,
                     min_height: float = 0.01, max_height: float = 0.5, tolerance: float = 0.02,
                     min_points: int = 30, toward: np.ndarray | None = np.zeros(3)) -> TabletopScene:
    """RANSAC the dominant plane, then cluster the points above it: the objects standing on the surface."""
    points = np.asarray(points, dtype=float)
    plane, inliers = ransac_plane(points, rng, threshold, toward=toward)
    above = np.flatnonzero(points_above_plane(points, plane, min_height, max_height))
    clusters = [above[c] for c in euclidean_clusters(points[above], tolerance, min_points)]
    return TabletopScene(plane, inliers, clusters)
