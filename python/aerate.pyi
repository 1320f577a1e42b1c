"""aerate: air bubbles for particle liquid simulations.

The engine over numpy arrays (``BubbleSim``), every particle format aerate
reads and writes (``read``, ``write``), and ``aerate run`` as a function
(``run``). Parameter names, units (metres, seconds), defaults and validation
are those of ``aerate run``'s TOML keys (``aerate config`` prints them).
"""

from os import PathLike
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

#: The engine's parameters: name -> (kind, choices); kind is "number",
#: "flag", "choice" or "vector".
PARAMETERS: Dict[str, Tuple[str, list]]

#: The file extensions aerate reads and writes.
EXTENSIONS: str

_Path = Union[str, "PathLike[str]"]
_Points = npt.ArrayLike
_Corners = Sequence[Sequence[float]]

class StepStats(TypedDict):
    """What one step did (``aerate_core::StepStats``)."""

    frame: int
    emitted: int
    emission_capped: int
    jets: int
    entrained: int
    culled_out_of_bounds: int
    culled_isolated: int
    burst: int
    merged: int
    foamed: int
    foam_expired: int
    alive: int
    water_particles: int
    water_cells: int
    enclosed_cells: int
    trapped_cells: int
    air_skipped: bool
    air_subgrid: float  # m^3, born below the grid
    air_pockets: float  # m^3, born of resolved pockets
    air_alive: float  # m^3, in the live bubbles
    air_released: float  # m^3, burst and foam expired
    air_escaped: float  # m^3, out of bounds, isolated, escaped
    air_capped: float  # m^3, not born for max_bubbles
    skipped_non_finite: int
    skipped_out_of_range: int

class Bubbles(TypedDict):
    """The bubbles alive, one row each, in the engine's order."""

    position: npt.NDArray[np.float32]  # (N, 3), m
    velocity: npt.NDArray[np.float32]  # (N, 3), m/s
    radius: npt.NDArray[np.float32]  # (N,), m
    id: npt.NDArray[np.uint64]  # (N,), stable over the run
    age: npt.NDArray[np.float32]  # (N,), s
    type: npt.NDArray[np.uint8]  # (N,), 0 a bubble, 1 a foam point

class Tick(TypedDict):
    """What ``run``'s progress callback is told after each frame."""

    frame: int
    done: int
    total: int
    alive: int
    emitted: int

class Totals(TypedDict):
    """What a whole ``run`` did."""

    frames: int
    emitted: int
    burst: int
    culled_isolated: int
    culled_out_of_bounds: int
    merged: int
    foamed: int
    foam_expired: int
    alive: int
    peak_alive: int
    skipped: int
    air_skipped: int
    warnings: List[str]  # the run's warnings and notes, each with its hints, as issued

class AerateWarning(UserWarning):
    """What aerate warns about through ``warnings``: a likely slip (a frame
    rate given as ``dt``, a ``BubbleSim`` with no spacing), and every warning
    and note of ``run`` (its hints in Python's keywords: ``max_bubbles=``)."""

class Interrupted(RuntimeError):
    """A run stopped by its progress callback, Ctrl-C or SIGTERM: every
    frame up to it is written whole, and ``resume=True`` continues."""

class BubbleSim:
    """The engine: water in, bubbles out, one step a frame (live mode).

    ``spacing`` is the water's particle spacing in metres: the defaults
    follow from it as in ``aerate run`` (a cell of two spacings, radii from a
    quarter to one spacing, particles covering half a spacing). Without it,
    the library's absolute defaults (a 0.1 m cell), with an
    ``AerateWarning`` unless ``cell_size`` is given. ``params`` are the engine's TOML keys
    (``aerate.PARAMETERS``), e.g. ``cell_size=0.1, radius_max=0.02,
    merge=True, up="z"``; ``bounds`` the container's two corners. A bad value
    raises ``ValueError`` naming the field.
    """

    def __init__(
        self,
        spacing: Optional[float] = None,
        *,
        bounds: Optional[_Corners] = None,
        **params: Any,
    ) -> None: ...
    @staticmethod
    def for_cache(**settings: Any) -> "BubbleSim":
        """A simulation with the parameters ``aerate run`` would choose for a
        cache (``input=`` and the run's other keys): the spacing measured and
        the bounds sampled from its frames. Stepping the same frames (in
        metres, each with ``dt`` the frames since the last one over ``fps``:
        ``4 / 24`` for a cache of every 4th frame at 24 fps) gives the run's
        bubbles."""
    def step(self, positions: _Points, velocities: _Points, dt: float) -> StepStats:
        """Steps over one frame of water: ``(N, 3)`` positions (m) and
        velocities (m/s); float32 C-contiguous arrays are read in place,
        others converted. ``dt`` is the time since the last frame (s); one
        over a second gets an ``AerateWarning`` (a frame rate given as dt?)."""
    def bubbles(self) -> Bubbles:
        """The bubbles alive, as new numpy arrays."""
    def write(self, path: _Path, *, ascii: bool = False, big_endian: bool = False, fps: float = 24.0) -> None:
        """Writes the bubbles with the attributes ``aerate run`` writes, in
        the format of the extension, atomically. A ``.usda`` stage says the
        engine's up axis, metres, ``fps`` and the steps taken as its time code."""
    def reset(self) -> None:
        """Forgets every bubble and starts again at step 0."""
    @property
    def frame(self) -> int:
        """Steps taken so far."""
    def __len__(self) -> int: ...

def read(path: _Path, *, raw: bool = False) -> Dict[str, np.ndarray]:
    """Reads a particle file under the names and types of
    ``BubbleSim.bubbles()``, whatever the file calls them: ``position``
    ``(N, 3)`` float32; ``velocity`` ``(N, 3)`` float32 (``v``,
    ``velocity``, ``vel``, or ``vx vy vz`` columns joined); ``id`` uint64
    (``id``, ``particleId``...); ``radius`` float32 (``pscale``,
    ``radiusPP``); ``type`` uint8; every other attribute by its own name
    (float32 or int64; ``(N,)`` or ``(N, C)``). ``raw=True`` gives every
    attribute under the file's own name and type. Raises ``OSError`` naming
    the file and the byte or line."""

def write(
    path: _Path,
    points: Mapping[str, npt.ArrayLike],
    *,
    ascii: bool = False,
    big_endian: bool = False,
) -> None:
    """Writes ``points`` (``position`` ``(N, 3)`` and any attributes by name;
    integer arrays as integers, others as float32) in the format of the
    extension, atomically."""

def run(
    *,
    config: Optional[_Path] = None,
    resume: bool = False,
    overwrite: bool = False,
    progress: Optional[Callable[[Tick], Optional[bool]]] = None,
    quiet: bool = True,
    **settings: Any,
) -> Totals:
    """``aerate run`` over a frame sequence, the same bytes as the command
    line: ``settings`` are its TOML keys (``input``, ``output``, ``frames``,
    ``fps``, ``threads``, the engine's parameters...). ``progress`` is called
    after each frame (a ``TypeError`` at once when it is not callable);
    returning ``False`` stops the run there with ``Interrupted``, and raising
    stops it with that exception (every frame up to it written;
    ``resume=True`` continues). A run refuses
    an output pattern that holds frames it would not write (an earlier
    run's); ``overwrite=True`` removes the pattern's files first."""
