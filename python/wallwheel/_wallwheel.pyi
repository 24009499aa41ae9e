"""Type stubs of the extension module ``wallwheel._wallwheel`` (see ``python/src/lib.rs``).

Errors: a wrong type or dtype raises ``TypeError``; a wrong shape, a NaN, an out-of-range or
unknown value raises ``ValueError``; both name the argument. A missing file raises
``FileNotFoundError``.
"""

from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
STANDARD_GRAVITY: float
"""Standard gravity (m/s²)."""
RACE_DT: float
"""The race's fixed physics step (s): 1/120."""

ArrayLike = Union[float, Sequence[float], npt.NDArray[Any]]
BoolLike = Union[bool, Sequence[bool], npt.NDArray[np.bool_]]

PresetName = Literal["bmw320i", "sport", "hatchback", "rally", "bench-box"]
"""A preset's name, as ``presets()`` lists them (a test keeps the two equal)."""
ModelName = Literal["default", "paper", "angular-velocity", "front-wheel", "pacejka"]
"""A wheel model's name, as ``models()`` lists them (a test keeps the two equal)."""

def presets() -> List[str]:
    """The library's presets by name (``bmw320i``, ``sport``, ``bench-box``, ...)."""

def models() -> List[str]:
    """The wheel models: ``default``, ``paper``, ``angular-velocity``, ``front-wheel``, ``pacejka``."""

def preset(name: PresetName) -> Dict[str, Any]:
    """A preset's settings as a dict with the library's flat keys (units and valid ranges:
    docs/scenario.md). Unknown names raise ValueError."""

def run_scenario(path: str) -> Dict[str, npt.NDArray[np.float64]]:
    """Run a scenario file as ``wallwheel run`` does: the CSV's columns in order, one float64
    entry per step, the very numbers the CSV prints (0/1 for the flags)."""

def scenario_hash(path: str) -> str:
    """The trajectory hash of a scenario file as ``wallwheel hash`` prints it (16 hex digits)."""

class Ground:
    """A static ground and its world's gravity. A mesh ground (from a file) joins these with
    the open-world work."""

    @staticmethod
    def plane(
        slope: float = 0.0,
        surface: str = "asphalt",
        friction: Optional[float] = None,
        gravity: float = ...,
    ) -> "Ground":
        """An infinite plane through the origin tilted by ``slope`` rad ([0, pi/2)), downhill
        along world +X. ``surface``: asphalt, concrete, gravel, grass, sand or ice;
        ``friction`` (>= 0) overrides its coefficient; ``gravity`` (m/s², [0, 100])."""

    @staticmethod
    def heightfield(
        heights: npt.NDArray[np.float64],
        cell: float,
        origin: Tuple[float, float] = (0.0, 0.0),
        surface: str = "asphalt",
        friction: Optional[float] = None,
        gravity: float = ...,
    ) -> "Ground":
        """A heightfield: ``heights[j, i]`` (m) is the height of the vertex at world
        ``(origin[0] + i*cell, origin[1] + j*cell)`` (rows along +Z, columns along +X), at
        least 2 x 2, float64; ``cell`` (m) > 0. No ground outside it."""

    @property
    def gravity(self) -> float:
        """Gravity along world -Y (m/s²)."""

    def sample(self, x: float, z: float) -> Optional[Tuple[float, npt.NDArray[np.float64], str, float]]:
        """``(height m, unit normal (3,), surface name, friction)`` under world (x, z), or None."""

class Vehicle:
    """One car: settings, wheel model, state and last step's telemetry."""

    def __init__(
        self,
        preset: PresetName = "bmw320i",
        model: ModelName = "default",
        settings: Optional[Dict[str, Any]] = None,
    ) -> None:
        """A car from ``preset``, its settings overridden by the keys of ``settings`` (flat
        keys as ``preset(name)`` gives them; unknown keys, wrong types and out-of-range values
        raise ValueError naming the key), with wheel ``model``."""

    def place(self, ground: Ground, x: float = 0.0, z: float = 0.0, heading: float = 0.0, speed: float = 0.0) -> None:
        """Rest the car on ``ground`` under world (x, z) (m), facing ``heading`` (rad about +Y,
        0 = +Z, pi/2 = +X), moving forward at ``speed`` (m/s)."""

    def step(
        self,
        ground: Ground,
        dt: float,
        throttle: float = 0.0,
        brake: float = 0.0,
        steer: float = 0.0,
        handbrake: bool = False,
        reverse: bool = False,
    ) -> None:
        """Advance by ``dt`` s ((0, 0.1]). throttle, brake in [0, 1]; steer (rad at the front
        wheels, + left); out-of-range values are clamped, NaN raises ValueError."""

    @property
    def state(self) -> Dict[str, Any]:
        """position (3,), orientation (4,) quaternion (x, y, z, w), velocity (3,),
        angular_velocity (3,) (world frame, m, m/s, rad/s); steer (rad); time (s)."""

    @property
    def telemetry(self) -> Dict[str, npt.NDArray[Any]]:
        """Last step, per wheel (4,): in_contact, sliding (bool); load (N); normal_impulse,
        lateral_impulse, longitudinal_impulse (N·s); slip_angle (rad); grip_use; steer (rad);
        suspension_length (m); center, contact_point, normal (4, 3) (world)."""

    @property
    def settings(self) -> Dict[str, Any]:
        """The settings (flat keys)."""

    @property
    def model(self) -> str: ...
    def snapshot(self) -> bytes:
        """The whole dynamic state as checksummed bytes."""

    def restore(self, data: bytes) -> None:
        """Continue from a snapshot, bit-identically."""

    def hash(self) -> int:
        """FNV-1a hash of the state's bits."""

class Fleet:
    """Many independent cars on one ground, stepped together in parallel (GIL released), each
    bit for bit as alone."""

    def __init__(
        self,
        n: int,
        preset: PresetName = "bmw320i",
        model: ModelName = "default",
        settings: Optional[Dict[str, Any]] = None,
    ) -> None: ...
    def __len__(self) -> int: ...
    def place(
        self,
        ground: Ground,
        x: ArrayLike,
        z: ArrayLike,
        heading: Optional[ArrayLike] = None,
        speed: Optional[ArrayLike] = None,
    ) -> None:
        """Place every car; each argument a number or an array of n."""

    def step(
        self,
        ground: Ground,
        dt: float,
        throttle: Optional[ArrayLike] = None,
        brake: Optional[ArrayLike] = None,
        steer: Optional[ArrayLike] = None,
        handbrake: Optional[BoolLike] = None,
        reverse: Optional[BoolLike] = None,
    ) -> None:
        """Step all cars by ``dt`` s; each control a number or an array of n."""

    def state(self) -> Dict[str, npt.NDArray[np.float64]]:
        """position (n, 3), orientation (n, 4), velocity (n, 3), angular_velocity (n, 3),
        steer (n,), time (n,)."""

    def telemetry(self) -> Dict[str, npt.NDArray[Any]]:
        """As ``Vehicle.telemetry`` with a leading axis of n."""

    def vehicle(self, i: int) -> Vehicle:
        """A copy of car i."""

    def hash(self) -> int: ...

class RaceEnvCore:
    """The native core of ``wallwheel.gym`` (use the Gymnasium classes there)."""

    def __init__(self, num_envs: int, config: Optional[Dict[str, Any]] = None) -> None: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def obs_len(self) -> int: ...
    @property
    def obs_names(self) -> List[str]: ...
    @property
    def step_seconds(self) -> float: ...
    @property
    def max_episode_steps(self) -> int: ...
    def reset(self, seed: Optional[int], obs: npt.NDArray[np.float32]) -> None: ...
    def reset_one(self, index: int, seed: Optional[int], obs: npt.NDArray[np.float32]) -> None: ...
    def step(
        self,
        actions: npt.NDArray[Any],
        autoreset: bool,
        obs: npt.NDArray[np.float32],
        reward: npt.NDArray[np.float64],
        terminated: npt.NDArray[np.bool_],
        truncated: npt.NDArray[np.bool_],
    ) -> None: ...
    def episodes(self) -> Dict[str, npt.NDArray[Any]]: ...
    def cars(self, index: int) -> npt.NDArray[np.float64]: ...
    def track(self) -> Dict[str, Any]: ...
