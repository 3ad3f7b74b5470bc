"""Dense probabilistic occupancy map (SPEC §3) with the paper's mapping metrics.

The map is a cube of log-odds voxels (float32) in the world frame, prior P = 0.5 everywhere.
Each call to :meth:`OccupancyMap.insert_point_cloud` integrates one camera's cloud: endpoint
voxels get an occupied update from the sensor model, voxels crossed before them a free update,
each voxel at most once per cloud with hits winning over free (OctoMap's semantics), with
clamping. :meth:`OccupancyMap.insert_depth_frame` does the same for a depth camera's frame,
using its pixel grid to test each voxel once instead of walking every ray. The map keeps its
total entropy (bits) and surface count up to date incrementally:

- map entropy ``IG_t = Σ_i H(P_t(m_i))`` in bits ([P] eq. 18),
- surface coverage ``SC_t = #{i : P_t(m_i) ≥ P_occ}`` ([P] eq. 20).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from envs import frame_insertion
from envs.geometry import check_rotation
from envs.sensor_model import SensorModel, log_odds_entropy_bits
from envs.voxel_kernels import (
    BLOCK_SHIFT,
    apply_marks,
    finite_bounds,
    mark_cloud,
    update_parameters,
)

if TYPE_CHECKING:
    from envs.camera import DepthFrame

INVALID_POINT_POLICIES = ("skip", "raise")


@dataclass(frozen=True)
class InsertionResult:
    """What one cloud insertion did.

    Attributes:
        n_points: points given.
        n_skipped: points dropped because a coordinate was NaN or infinite.
        n_free_updates: voxels that received a free update.
        n_hit_updates: voxels that received an occupied update.
        entropy_change: change of the map entropy in bits (negative means information gained).
        surface_change: change of the surface count SC.
    """

    n_points: int
    n_skipped: int
    n_free_updates: int
    n_hit_updates: int
    entropy_change: float
    surface_change: int


def _as_point(value: ArrayLike, name: str) -> NDArray[np.float64]:
    point = np.asarray(value, dtype=np.float64)
    if point.shape != (3,):
        raise ValueError(f"{name} must have shape (3,), got {point.shape}")
    if not np.all(np.isfinite(point)):
        raise ValueError(f"{name} must be finite, got {point}")
    return point


def _faces(keys: NDArray[np.float64], resolution: float) -> NDArray[np.float64]:
    """(3,) per axis the smallest coordinate (m) whose voxel key ``floor(x / δ)`` is ``keys``:
    the voxels' low faces as the keys place them (``key·δ`` may be one ulp off)."""
    faces = keys * resolution
    for a in range(3):
        while np.floor(faces[a] / resolution) < keys[a]:
            faces[a] = np.nextafter(faces[a], np.inf)
        while np.floor(np.nextafter(faces[a], -np.inf) / resolution) >= keys[a]:
            faces[a] = np.nextafter(faces[a], -np.inf)
    return faces


class OccupancyMap:
    """Dense log-odds occupancy grid.

    Args:
        center: (3,) world position in metres the cube is centred on (the grid's minimum corner
            is snapped to a multiple of the resolution, so voxels align with OctoMap's keys).
        size: edge length(s) of the mapped box in metres, a scalar for a cube or (3,).
        sensor_model: inverse sensor model; its ``resolution`` is the voxel edge δ in metres.
    """

    def __init__(
        self,
        center: ArrayLike = (0.0, 0.0, 0.0),
        size: float | ArrayLike = 15.0,
        sensor_model: SensorModel | None = None,
    ) -> None:
        self.sensor_model = sensor_model if sensor_model is not None else SensorModel()
        res = self.sensor_model.resolution
        center_arr = _as_point(center, "center")
        size_in = np.asarray(size, dtype=np.float64)
        if size_in.shape not in ((), (3,)):
            raise ValueError(f"size must be a number or 3 numbers (m), got shape {size_in.shape}")
        size_arr = np.broadcast_to(size_in, (3,)).copy()
        if not np.all(np.isfinite(size_arr) & (size_arr >= res)):
            raise ValueError(f"size must be >= resolution ({res} m) on every axis, got {size_arr}")
        shape = np.maximum(np.round(size_arr / res).astype(np.int64), 1)
        n_voxels = int(np.prod(shape))
        if n_voxels > 2**31 - 1:
            raise ValueError(
                f"size {size_arr} m at resolution {res} m gives {n_voxels} voxels; "
                "use a coarser resolution or a smaller box (at most 2^31 - 1 voxels)"
            )
        self.shape: tuple[int, int, int] = (int(shape[0]), int(shape[1]), int(shape[2]))
        self._shape_arr = shape
        # The origin is a whole number of voxels (its key); a point's voxel index is
        # floor(p / δ) − key, which does not depend on the centre (OctoMap's keys).
        self._origin_key = np.round((center_arr - shape * res / 2) / res)
        self.grid_origin: NDArray[np.float64] = _faces(self._origin_key, res)
        self._high_corner = _faces(self._origin_key + shape, res)
        self._log_odds = np.zeros(n_voxels, dtype=np.float32)
        self._marks = np.zeros(n_voxels, dtype=np.uint8)
        self._block_shape = -(-shape // (1 << BLOCK_SHIFT))
        self._blocks = np.zeros(int(np.prod(self._block_shape)), dtype=np.uint8)
        self._ray_buffers: dict[tuple, frame_insertion.RayBuffers] = {}
        self._update = update_parameters(self.sensor_model)
        # The map as the depth-frame kernels take it (the arrays are only ever changed in place).
        self._kernel_grid = (
            self._log_odds,
            self._marks,
            self._blocks,
            self._block_shape,
            self._shape_arr,
            self.grid_origin,
            self.sensor_model.resolution,
        )
        self._entropy = float(n_voxels)
        self._surface = 0

    # ----------------------------------------------------------------------------- geometry
    @property
    def resolution(self) -> float:
        """Voxel edge length δ in metres."""
        return self.sensor_model.resolution

    @property
    def n_voxels(self) -> int:
        return self._log_odds.size

    @property
    def bounds(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """World-frame minimum and maximum corners of the grid, metres."""
        return self.grid_origin.copy(), self._high_corner.copy()

    def world_to_index(self, points: ArrayLike) -> NDArray[np.int64]:
        """(N, 3) voxel indices of world points (N, 3); out-of-grid points get -1 rows."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        keys = self.voxel_keys(pts)
        outside = np.any((keys < 0) | (keys >= self._shape_arr), axis=1) | ~np.all(
            np.isfinite(pts), axis=1
        )
        idx = np.where(outside[:, None], -1.0, keys).astype(np.int64)
        return idx

    def voxel_keys(self, points: ArrayLike) -> NDArray[np.float64]:
        """(N, 3) voxel indices of world points (N, 3), unclipped (floats, so a point far
        outside the grid does not overflow): ``floor(p / δ) − floor(origin / δ)``, the index
        the kernels give (:func:`envs.voxel_walk.grid_coordinate`), whatever the centre."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        with np.errstate(invalid="ignore"):
            return np.floor(pts / self.resolution) - self._origin_key

    def index_to_world(self, indices: ArrayLike) -> NDArray[np.float64]:
        """World-frame centres (N, 3) in metres of voxel indices (N, 3)."""
        idx = np.asarray(indices, dtype=np.float64).reshape(-1, 3)
        return self.grid_origin + (idx + 0.5) * self.resolution

    # ------------------------------------------------------------------------------- state
    @property
    def log_odds(self) -> NDArray[np.float32]:
        """Read-only (nx, ny, nz) view of the log-odds grid."""
        view = self._log_odds.reshape(self.shape).view()
        view.flags.writeable = False
        return view

    @property
    def touched_blocks(self) -> NDArray[np.uint8]:
        """Read-only grid of blocks of ``2**BLOCK_SHIFT`` voxels per axis, shape
        ``ceil(shape / 2**BLOCK_SHIFT)``: 1 where some voxel of the block has been updated since
        the last reset, 0 where every voxel is still at the prior (L = 0).

        Ray kernels skip reading untouched blocks: a block byte stays in cache where the grid
        of float32 log-odds does not.
        """
        view = self._blocks.reshape(tuple(self._block_shape)).view()
        view.flags.writeable = False
        return view

    def probabilities(self) -> NDArray[np.float64]:
        """(nx, ny, nz) occupancy probabilities."""
        return 1.0 / (1.0 + np.exp(-self._log_odds.astype(np.float64).reshape(self.shape)))

    @property
    def entropy(self) -> float:
        """Map entropy IG_t in bits ([P] eq. 18), kept up to date incrementally."""
        return self._entropy

    @property
    def surface_count(self) -> int:
        """SC_t: number of voxels with P ≥ P_occ ([P] eq. 20)."""
        return self._surface

    def occupied_mask(self) -> NDArray[np.bool_]:
        """(nx, ny, nz) mask of voxels with P ≥ P_occ."""
        threshold = np.float32(self.sensor_model.occupied_threshold_log_odds)
        return (self._log_odds >= threshold).reshape(self.shape)

    def known_mask(self) -> NDArray[np.bool_]:
        """(nx, ny, nz) mask of voxels that received at least one net update (L ≠ 0)."""
        return (self._log_odds != 0).reshape(self.shape)

    def recompute_metrics(self) -> tuple[float, int]:
        """Entropy (bits) and surface count recomputed from scratch over the whole grid."""
        entropy = float(np.sum(log_odds_entropy_bits(self._log_odds.astype(np.float64))))
        return entropy, int(np.count_nonzero(self.occupied_mask()))

    def reset(self) -> None:
        """Back to the prior P = 0.5 everywhere."""
        self.fill(0.0)

    def fill(self, log_odds: float) -> None:
        """Set every voxel to the same belief ``log_odds`` (clamped as updates are) and
        recompute the metrics: a prior other than P = 0.5, or a saturated map in tests."""
        if not np.isfinite(log_odds):
            raise ValueError(f"log_odds must be finite, got {log_odds}")
        model = self.sensor_model
        value = np.float32(min(max(log_odds, model.clamp_min_log_odds), model.clamp_max_log_odds))
        self._log_odds.fill(value)
        self._marks.fill(0)
        self._blocks.fill(0 if value == 0 else 1)
        if value == 0:  # the prior: 1 bit per voxel, nothing occupied
            self._entropy, self._surface = float(self.n_voxels), 0
        else:
            self._entropy, self._surface = self.recompute_metrics()

    # ----------------------------------------------------------------------------- updates
    def insert_point_cloud(
        self, origin: ArrayLike, points: ArrayLike, invalid_points: str = "skip"
    ) -> InsertionResult:
        """Integrate one cloud measured from ``origin``.

        Args:
            origin: (3,) optical centre in world coordinates, metres; must be finite.
            points: (N, 3) measured endpoints in world coordinates, metres. N may be 0.
                Endpoints outside the grid update the free voxels up to the grid boundary and
                nothing outside it.
            invalid_points: ``"skip"`` drops points with NaN/inf coordinates (a depth camera's
                pixels without return); ``"raise"`` rejects such a cloud.

        Returns:
            The :class:`InsertionResult` of this cloud.
        """
        if invalid_points not in INVALID_POINT_POLICIES:
            raise ValueError(
                f"invalid_points must be one of {INVALID_POINT_POLICIES}, got {invalid_points!r}"
            )
        origin_arr = _as_point(origin, "origin")
        pts = np.asarray(points, dtype=np.float64)
        if pts.ndim != 2 or pts.shape[1] != 3:
            raise ValueError(f"points must have shape (N, 3), got {pts.shape}")
        pts = np.ascontiguousarray(pts)
        n_points = pts.shape[0]
        n_skipped, low, high = finite_bounds(pts)
        if n_skipped and invalid_points == "raise":
            raise ValueError(
                f"points contains {n_skipped} of {n_points} rows with NaN or inf coordinates"
            )
        if n_skipped:
            pts = np.ascontiguousarray(pts[np.all(np.isfinite(pts), axis=1)])
        box = self._touched_box(origin_arr, low, high) if len(pts) else None
        if box is None:
            return InsertionResult(n_points, n_skipped, 0, 0, 0.0, 0)
        model = self.sensor_model
        mark_cloud(
            self._marks, origin_arr, pts, self.grid_origin, model.resolution, self._shape_arr
        )
        d_entropy, d_surface, n_free, n_hit = apply_marks(
            self._log_odds,
            self._marks,
            self._blocks,
            self._block_shape,
            box[0],
            box[1],
            self._shape_arr,
            origin_arr,
            self.grid_origin,
            model.resolution,
            self._update,
        )
        self._entropy += d_entropy
        self._surface += int(d_surface)
        return InsertionResult(
            n_points, n_skipped, int(n_free), int(n_hit), float(d_entropy), int(d_surface)
        )

    def insert_depth_frame(self, frame: DepthFrame) -> InsertionResult:
        """Integrate a depth camera's frame: the same update as :meth:`insert_point_cloud` of
        ``frame.points_world`` from ``frame.origin``, found voxel by voxel
        (:mod:`envs.frame_insertion`) instead of ray by ray: 2–3× faster for a full
        224 × 171 frame at 2–4 m (``experiments.bench.bench_map``), about as fast for the
        short-range frames of the scheduling scenes.

        The two differ only where a ray passes exactly through a voxel edge: the ray walk then
        also frees one side neighbour. Frames whose optical centre lies outside the grid or
        within a few voxels of its border are inserted by the ray walk.

        Args:
            frame: a :class:`~envs.camera.DepthFrame`; its ``points_world`` must lie on the rays
                of its valid (finite-depth) pixels, in row-major pixel order, as
                :meth:`envs.camera.DepthCamera.render` makes them.
        """
        intrinsics = frame.intrinsics
        height, width = intrinsics.height, intrinsics.width
        depth = np.asarray(frame.depth)
        if depth.shape != (height, width):
            raise ValueError(f"frame.depth must have shape {(height, width)}, got {depth.shape}")
        pixels = frame_insertion.valid_pixels(np.ascontiguousarray(depth, dtype=np.float64))
        points = np.ascontiguousarray(frame.points_world, dtype=np.float64)
        if points.shape != (len(pixels), 3):
            raise ValueError(
                f"frame.points_world must have shape ({len(pixels)}, 3), one row per finite "
                f"depth pixel, got {points.shape}"
            )
        origin = _as_point(frame.origin, "frame.origin")
        rotation = check_rotation(frame.rotation, "frame.rotation")
        focal = (float(intrinsics.fx), float(intrinsics.fy))
        image_shape = (height, width)
        buffers = self._ray_buffers.get((image_shape, focal))
        if buffers is None:
            # The near box is sized for any rotation; the walk goes as far as this one needs.
            longest = frame_insertion.near_length(height, width, *focal)
            buffers = frame_insertion.RayBuffers.allocate(
                height, width, 2 * frame_insertion.near_reach(longest) + 1
            )
            self._ray_buffers[(image_shape, focal)] = buffers
        reach = (buffers.near.shape[0] - 1) // 2
        first = self.voxel_keys(origin)[0]
        if not len(points) or not np.all((first >= reach) & (first + reach < self._shape_arr)):
            # The voxel pass needs the box around the optical centre whose voxels it walks
            # inside the grid: where rays leave the grid right away, the ray walk's clipping
            # settles ties at the border. The ray walk takes any origin.
            return self.insert_point_cloud(origin, points, invalid_points="raise")
        near = frame_insertion.near_length(
            height, width, *focal, depth_extent=float(np.abs(rotation[:, 2]).sum())
        )
        bad_row, d_entropy, d_surface, n_free, n_hit = frame_insertion.insert_frame(
            self._kernel_grid,
            points,
            pixels,
            origin,
            rotation,
            focal,
            image_shape,
            near,
            buffers,
            self._update,
        )
        if bad_row >= 0:
            if not np.all(np.isfinite(points[bad_row])):
                raise ValueError(f"frame.points_world row {bad_row} is not finite")
            raise ValueError(
                f"frame.points_world row {bad_row} does not lie on the ray of its pixel "
                f"{divmod(int(pixels[bad_row]), width)} (row, column); insert_point_cloud "
                "takes any cloud"
            )
        self._entropy += d_entropy
        self._surface += d_surface
        return InsertionResult(len(points), 0, n_free, n_hit, d_entropy, d_surface)

    def _touched_box(
        self,
        origin: NDArray[np.float64],
        points_low: NDArray[np.float64],
        points_high: NDArray[np.float64],
    ) -> tuple[NDArray[np.int64], NDArray[np.int64]] | None:
        """Inclusive voxel-index box containing every voxel the cloud's rays can touch.

        Each ray is the segment from ``origin`` to its point, so the box of the origin and the
        points (bounds (3,), (3,)), clipped to the grid, contains all of them. None when it
        misses the grid.
        """
        lo = np.minimum(points_low, origin)
        hi = np.maximum(points_high, origin)
        grid_lo, grid_hi = self.bounds
        if np.any(hi < grid_lo) or np.any(lo > grid_hi):
            return None
        box_lo = self.voxel_keys(np.maximum(lo, grid_lo))[0]
        box_hi = self.voxel_keys(np.minimum(hi, grid_hi))[0]
        last = self._shape_arr - 1
        box_lo = np.clip(box_lo.astype(np.int64), 0, last)
        box_hi = np.clip(box_hi.astype(np.int64), 0, last)
        return box_lo, box_hi
