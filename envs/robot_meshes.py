"""Collision meshes of a URDF robot's links, read from its PyBullet shapes.

Each link's mesh is in the URDF link frame (PyBullet reports shapes relative to the link's
inertial frame; the caller passes those frames). Boxes, spheres, cylinders and capsules are
tessellated here; mesh files are read with trimesh. Lengths in metres.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pybullet
import trimesh
from numpy.typing import ArrayLike, NDArray

from envs.geometry import quaternion_to_matrix

__all__ = ["LinkMeshes", "read_collision_meshes", "transform"]

CYLINDER_SECTIONS = 32  # divisible by 4 so tessellated cylinders keep the mirror symmetries
SPHERE_SUBDIVISIONS = 3


def _shape_mesh(
    geometry_type: int, dimensions: tuple[float, ...], filename: bytes
) -> trimesh.Trimesh:
    """Triangle mesh of one PyBullet collision shape in its own shape frame."""
    if geometry_type == pybullet.GEOM_BOX:
        return trimesh.creation.box(extents=dimensions)
    if geometry_type == pybullet.GEOM_SPHERE:
        return trimesh.creation.icosphere(SPHERE_SUBDIVISIONS, radius=dimensions[0])
    if geometry_type == pybullet.GEOM_CYLINDER:
        return trimesh.creation.cylinder(
            radius=dimensions[1], height=dimensions[0], sections=CYLINDER_SECTIONS
        )
    if geometry_type == pybullet.GEOM_CAPSULE:
        return trimesh.creation.capsule(height=dimensions[0], radius=dimensions[1])
    if geometry_type == pybullet.GEOM_MESH:
        path = filename.decode()
        if not Path(path).is_file():
            raise ValueError(f"collision mesh file {path!r} cannot be read")
        # The file's own triangles (PyBullet collides with their convex hull on moving bodies).
        mesh = trimesh.load(path, force="mesh", process=False)
        mesh.apply_scale(dimensions)
        return mesh
    raise ValueError(f"unsupported PyBullet collision geometry type {geometry_type}")


def transform(position: ArrayLike, quaternion: ArrayLike) -> NDArray[np.float64]:
    """4 x 4 homogeneous transform of a position (3,) and an (x, y, z, w) quaternion."""
    matrix = np.eye(4)
    matrix[:3, :3] = quaternion_to_matrix(quaternion)
    matrix[:3, 3] = position
    return matrix


@dataclasses.dataclass(frozen=True)
class LinkMeshes:
    """All links' collision meshes, separately and as one indexed triangle set.

    ``link_meshes[k]`` is link k's mesh in its link frame (empty if it has no shapes);
    ``local_vertices`` (V, 3) are every link's vertices in their own link frames, ``faces``
    (F, 3) index them, ``face_link`` (F,) and ``vertex_link`` (V,) give each face's and
    vertex's link index.
    """

    link_meshes: list[trimesh.Trimesh]
    local_vertices: NDArray[np.float64]
    faces: NDArray[np.int64]
    face_link: NDArray[np.int64]
    vertex_link: NDArray[np.int64]


def read_collision_meshes(
    client: int, body: int, inertial: Sequence[NDArray[np.float64]]
) -> LinkMeshes:
    """The collision meshes of every link of ``body`` (link k = PyBullet link k − 1, the base
    first), ``inertial[k]`` being link k's inertial frame in its link frame (4 x 4)."""
    vertices, faces, face_link = [], [], []
    offset = 0
    link_meshes: list[trimesh.Trimesh] = []
    for k in range(len(inertial)):
        parts = []
        for shape in pybullet.getCollisionShapeData(body, k - 1, physicsClientId=client):
            mesh = _shape_mesh(shape[2], shape[3], shape[4])
            mesh.apply_transform(inertial[k] @ transform(shape[5], shape[6]))
            parts.append(mesh)
        link_mesh = trimesh.util.concatenate(parts) if parts else trimesh.Trimesh()
        link_meshes.append(link_mesh)
        vertices.append(np.asarray(link_mesh.vertices, dtype=np.float64).reshape(-1, 3))
        faces.append(np.asarray(link_mesh.faces, dtype=np.int64).reshape(-1, 3) + offset)
        face_link.append(np.full(len(faces[-1]), k))
        offset += len(vertices[-1])
    return LinkMeshes(
        link_meshes=link_meshes,
        local_vertices=np.concatenate(vertices),
        faces=np.concatenate(faces),
        face_link=np.concatenate(face_link),
        # Posing gathers each vertex's link pose: one batched product instead of a loop per link.
        vertex_link=np.repeat(np.arange(len(vertices)), [len(v) for v in vertices]),
    )
