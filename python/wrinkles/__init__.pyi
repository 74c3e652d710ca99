# Type stubs of the compiled module (wrinkles._wrinkles); the docstrings are in the module itself.
from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

SMOOTHING: tuple[str, ...]
MEASURES: tuple[str, ...]

class Error(Exception):
    code: str

class TemporalState:
    def __init__(self) -> None: ...
    def reset(self) -> None: ...
    @property
    def started(self) -> bool: ...

class Topology:
    def __init__(
        self,
        positions: npt.ArrayLike,
        indices: npt.ArrayLike,
        *,
        smoothing: str = "angle",
        weld_epsilon: float = 0.0,
        uvs: Optional[npt.ArrayLike] = None,
        block_faces: int = 0,
    ) -> None: ...
    def weights(
        self,
        deformed: npt.ArrayLike,
        *,
        gain_stretch: float = 1.0,
        gain_compress: float = 1.0,
        bias: Optional[npt.ArrayLike] = None,
        threads: Optional[int] = None,
        measure: str = "area",
        iterations: int = 0,
        power: float = 1.0,
        attack: float = 0.0,
        release: float = 0.0,
        state: Optional[TemporalState] = None,
        dt: float = 0.0,
        out: Optional[npt.NDArray[np.float32]] = None,
        return_stats: bool = False,
        precision: str = "exact",
    ) -> Any: ...
    def face_weights(self, deformed: npt.ArrayLike) -> npt.NDArray[np.float32]: ...
    def save(self) -> bytes: ...
    @staticmethod
    def load(bytes: bytes) -> "Topology": ...
    @property
    def vertex_count(self) -> int: ...
    @property
    def face_count(self) -> int: ...
    @property
    def point_count(self) -> int: ...
    @property
    def seam_vertex_count(self) -> int: ...
    @property
    def degenerate_face_count(self) -> int: ...
    @property
    def ill_conditioned_face_count(self) -> int: ...
    @property
    def smoothing(self) -> str: ...
    @property
    def point_ids(self) -> npt.NDArray[np.uint32]: ...
    @property
    def rest_areas(self) -> npt.NDArray[np.float32]: ...

def composite(
    base: npt.NDArray[Any],
    maps: Sequence[npt.NDArray[Any]],
    *,
    masks: Optional[Sequence[npt.NDArray[Any]]] = None,
    weights: npt.ArrayLike,
    blend: str = "whiteout",
    green: str = "opengl",
    output_green: Optional[str] = None,
    bits: Optional[int] = None,
    channels: Optional[int] = None,
    threads: Optional[int] = None,
) -> npt.NDArray[Any]: ...

class Character:
    @property
    def path(self) -> str: ...
    @property
    def has_rig(self) -> bool: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def animations(self) -> list[str]: ...
    @property
    def durations(self) -> list[float]: ...
    @property
    def parts(self) -> list[dict[str, Any]]: ...
    def deformed(self, node: Union[int, str], time: float = 0.0, animation: Union[int, str, None] = None) -> npt.NDArray[np.float32]: ...
    def weights(
        self,
        *,
        time: float = 0.0,
        animation: Union[int, str, None] = None,
        nodes: Optional[Sequence[Union[int, str]]] = None,
        smoothing: Optional[str] = None,
        gain_stretch: Optional[float] = None,
        gain_compress: Optional[float] = None,
        measure: Optional[str] = None,
        iterations: Optional[int] = None,
        power: Optional[float] = None,
        attack: Optional[float] = None,
        release: Optional[float] = None,
        step: float = 1.0 / 60,
        threads: Optional[int] = None,
        precision: str = "exact",
    ) -> dict[int, npt.NDArray[np.float32]]: ...
    def bake(self, *, time: float = 0.0, top_k: int = -1, bits: Optional[int] = None, threads: Optional[int] = None) -> npt.NDArray[Any]: ...

def load(path: str, nodes: Optional[Sequence[str]] = None) -> Character: ...
def read_image(path: str) -> npt.NDArray[Any]: ...
def write_image(path: str, image: npt.NDArray[Any]) -> None: ...
