"""Per-camera, per-pixel-block probability that a pixel returns a point within range.

Each camera's image is cut into ``blocks = (columns, rows)`` rectangles. Each (camera, block)
keeps a Beta belief over the share of its pixels that return a point, updated after every
frame of that camera with the share of its probe rays that returned (weighted by how many
probes fell in the block, at most ``frame_weight``), and forgetting older frames by ``memory``
per frame so that a walking robot's cameras can change their minds. The estimate is the
Beta mean.

The environment does not hand schedulers the frames, so whether a probe ray returned is read
from the map (:func:`observe_returns`): the ray returned if the frame changed the log-odds of
its voxels beyond the near distance, or if the map now holds a surface on it within range
(a surface voxel already at the clamp no longer changes).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

CHANGE_TOLERANCE = 1e-6  # log-odds; a fingerprint differing by more changed


@dataclass(frozen=True)
class ReturnModelSettings:
    """Settings of a :class:`ReturnModel`.

    Attributes:
        blocks: (columns, rows) of pixel blocks per image.
        prior_returns, prior_misses: Beta prior pseudo-counts of every block (mean
            ``prior_returns / (prior_returns + prior_misses)`` before any frame).
        frame_weight: pseudo-observations one frame is worth at most per block.
        memory: factor in (0, 1] applied to a block's counts before each new frame of its
            camera (1: never forget).
    """

    blocks: tuple[int, int] = (4, 4)
    prior_returns: float = 0.5
    prior_misses: float = 0.5
    frame_weight: float = 16.0
    memory: float = 0.8

    def __post_init__(self) -> None:
        b = self.blocks
        if not (
            isinstance(b, tuple)
            and len(b) == 2
            and all(isinstance(v, int) and not isinstance(v, bool) and v >= 1 for v in b)
        ):
            raise ValueError(f"return_blocks must be 2 integers >= 1 (columns, rows), got {b!r}")
        for name in ("prior_returns", "prior_misses", "frame_weight"):
            value = getattr(self, name)
            if isinstance(value, bool) or not (isinstance(value, int | float) and value > 0):
                raise ValueError(f"return_{name} must be a number > 0, got {value!r}")
            if not np.isfinite(value):
                raise ValueError(f"return_{name} must be finite, got {value!r}")
        m = self.memory
        if isinstance(m, bool) or not (isinstance(m, int | float) and 0 < m <= 1):
            raise ValueError(f"return_memory must be in (0, 1], got {m!r}")


class ReturnModel:
    """Return probability per (camera, pixel block), learned online (see module docstring).

    Args:
        n_cameras: K.
        image_shape: (height, width) in pixels.
        settings: :class:`ReturnModelSettings`.
    """

    def __init__(
        self, n_cameras: int, image_shape: tuple[int, int], settings: ReturnModelSettings
    ) -> None:
        self.settings = settings
        height, width = image_shape
        columns, rows = settings.blocks
        self.n_blocks = columns * rows
        self._width = width
        self._block_of_column = np.minimum(np.arange(width) * columns // width, columns - 1)
        self._block_of_row = np.minimum(np.arange(height) * rows // height, rows - 1)
        self.returns = np.full((n_cameras, self.n_blocks), float(settings.prior_returns))
        self.misses = np.full((n_cameras, self.n_blocks), float(settings.prior_misses))

    def block_of_pixels(self, pixels: NDArray[np.int64]) -> NDArray[np.int64]:
        """Block index of row-major flat pixel indices (any shape)."""
        rows, columns = np.divmod(pixels, self._width)
        return self._block_of_row[rows] * self.settings.blocks[0] + self._block_of_column[columns]

    def rate(self, camera: int | NDArray[np.int64], blocks: NDArray[np.int64]) -> NDArray:
        """Estimated return probability of ``blocks`` of ``camera`` (broadcast together)."""
        a = self.returns[camera, blocks]
        return a / (a + self.misses[camera, blocks])

    def update(self, camera: int, blocks: NDArray[np.int64], returned: NDArray[np.bool_]) -> None:
        """Learn from one frame of ``camera``: probe rays in ``blocks`` (N,) that ``returned``."""
        s = self.settings
        probes = np.bincount(blocks, minlength=self.n_blocks).astype(float)
        hits = np.bincount(blocks, weights=returned.astype(float), minlength=self.n_blocks)
        seen = probes > 0
        weight = np.minimum(probes, s.frame_weight)
        share = np.divide(hits, probes, out=np.zeros_like(hits), where=seen)
        self.returns[camera, seen] = s.memory * self.returns[camera, seen] + (weight * share)[seen]
        self.misses[camera, seen] = (
            s.memory * self.misses[camera, seen] + (weight * (1 - share))[seen]
        )


def observe_returns(
    before: NDArray[np.float64], after: NDArray[np.float64], surface_after: NDArray[np.bool_]
) -> NDArray[np.bool_]:
    """Which probe rays returned: fingerprints (:func:`agents.ray_fingerprints.ray_fingerprints`)
    changed across the frame's insertion, or a surface lies on the ray afterwards."""
    return (np.abs(after - before) > CHANGE_TOLERANCE) | surface_after
