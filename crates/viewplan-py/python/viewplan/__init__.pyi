import os
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
EXAMPLES: list[str]
"""The built-in example parts: parallelepiped, gear, hirth, bracket."""
OPTIONS: list[str]
"""The keyword options `plan` takes."""

PathLike = Union[str, os.PathLike[str]]
Mesh = Union[PathLike, Tuple[npt.ArrayLike, npt.ArrayLike]]

class Plan:
    """A finished plan: the poses in visiting order and what they see."""

    @property
    def joint_names(self) -> list[str]: ...
    @property
    def joint_values(self) -> npt.NDArray[np.float64]:
        """(poses, joints), metres and radians, visiting order."""
    @property
    def camera_in_object(self) -> npt.NDArray[np.float64]:
        """(poses, 4, 4): the camera in the part's frame, metres."""
    @property
    def object_in_world(self) -> npt.NDArray[np.float64]:
        """(poses, 4, 4): the part in the world frame, metres."""
    @property
    def camera_in_world(self) -> npt.NDArray[np.float64]:
        """(poses, 4, 4): the camera in the world frame, metres."""
    @property
    def face_hits(self) -> npt.NDArray[np.uint32]:
        """(faces,): how many of the plan's poses see each face."""
    @property
    def inspectable(self) -> npt.NDArray[np.bool_]:
        """(faces,): the faces not on the fixture."""
    @property
    def coverage_by_count(self) -> float: ...
    @property
    def coverage_by_area(self) -> float: ...
    @property
    def method(self) -> str: ...
    @property
    def lp_bound(self) -> float: ...
    @property
    def tour_time(self) -> float: ...
    def to_json(self) -> str:
        """plan.json's text."""
    def write(self, dir: PathLike) -> None:
        """Writes plan.json, coverage.ply, coverage.glb and report.html into `dir` (atomically).

        Raises OSError when the folder cannot be written."""
    def __len__(self) -> int: ...

def plan(
    mesh: Mesh,
    units: str = "mm",
    up: str = "+z",
    cell: Optional[PathLike] = None,
    sensor: Optional[PathLike] = None,
    method: str = "global",
    seed: int = 0,
    *,
    ipcs: int = 50,
    standoff: Optional[float] = None,
    scale: float = 1.0,
    tolerance: float = 0.02e-3,
    cover_time_limit: float = 60.0,
    coverage_target: Optional[float] = None,
    weight_a: float = 1.0,
    weight_b: float = 1.0,
    epsilon: float = 1.0,
    bo_iterations: int = 60,
    bo_refit_every: int = 5,
    ws_count: Optional[int] = None,
    bc_start_only: bool = False,
    aim_rounds: int = 4,
    aim_faces: int = 48,
    generation_rounds: int = 12,
    generation_starts: int = 16,
    reachable: bool = True,
    reach_round: int = 1000,
    reach_min_growth: float = 1e-4,
    reach_max_samples: int = 20000,
) -> Plan:
    """Plans the inspection of a part, as `viewplan plan`. Raises ValueError on bad input."""

def visibility(
    mesh: Mesh,
    poses: npt.ArrayLike,
    units: str = "mm",
    up: str = "+z",
    scale: float = 1.0,
    sensor: Optional[PathLike] = None,
    occluders: Sequence[PathLike] = (),
    tolerance: float = 0.02e-3,
) -> npt.NDArray[np.bool_]:
    """(faces, poses): which faces each camera_in_object pose sees, as `viewplan coverage`."""

def example(name: str) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """A built-in example part as (vertices, faces), millimetres, +z up."""
