"""Type hints of the compiled module (see ``spherical_laguerre`` for the documented class)."""

import numpy as np
from numpy.typing import NDArray

EARTH_RADIUS_KM: float

def lon_lat_to_xyz(lon: NDArray[np.float64], lat: NDArray[np.float64]) -> NDArray[np.float64]: ...

_CertificateTuple = tuple[bool, int, list[str], tuple[int, int, int, int, int, int, int]]

def certify_regions(
    points: NDArray[np.float64],
    radii: NDArray[np.float64] | None,
    center: tuple[float, float, float],
    radius: float,
    vertices: NDArray[np.float64],
    indptr: NDArray[np.int64],
    indices: NDArray[np.int64],
    duplicates: NDArray[np.int64],
    tolerance: float,
) -> _CertificateTuple: ...

class Diagram:
    """A diagram on the unit sphere with its caps; arrays are float64 or int64."""

    @staticmethod
    def from_points(
        points: NDArray[np.float64],
        radii: NDArray[np.float64] | None,
        center: tuple[float, float, float],
        method: str,
    ) -> Diagram: ...
    @staticmethod
    def from_lon_lat(
        lon: NDArray[np.float64],
        lat: NDArray[np.float64],
        radii_km: NDArray[np.float64] | None,
        sphere_radius_km: float,
        method: str,
    ) -> Diagram: ...
    def __len__(self) -> int: ...
    @property
    def method(self) -> str: ...
    def centres(self) -> NDArray[np.float64]: ...
    def radii(self) -> NDArray[np.float64]: ...
    def vertices(
        self, radius: float, center: tuple[float, float, float]
    ) -> NDArray[np.float64]: ...
    def regions_csr(self) -> tuple[NDArray[np.int64], NDArray[np.int64]]: ...
    def regions(self) -> list[list[int]]: ...
    def areas(self) -> NDArray[np.float64]: ...
    def ridges(self) -> tuple[NDArray[np.int64], NDArray[np.int64]]: ...
    def duplicates(self) -> NDArray[np.int64]: ...
    def empty(self) -> NDArray[np.bool_]: ...
    def locate(
        self, q: NDArray[np.float64], center: tuple[float, float, float]
    ) -> tuple[NDArray[np.int64], NDArray[np.bool_]]: ...
    def union(
        self, radius: float, center: tuple[float, float, float]
    ) -> tuple[
        float,
        NDArray[np.int64],
        NDArray[np.float64],
        NDArray[np.float64],
        NDArray[np.bool_],
        NDArray[np.int64],
    ]: ...
    def components(self) -> tuple[int, NDArray[np.int64]]: ...
    def centroids(
        self, radius: float, center: tuple[float, float, float]
    ) -> NDArray[np.float64]: ...
    def geojson(
        self,
        kind: str,
        names: list[str],
        columns: list[list[str]],
        text: list[bool],
        sphere_radius_km: float,
        delaunay: bool,
    ) -> str: ...
    def certify(self) -> _CertificateTuple: ...
    def check(self) -> tuple[list[str], list[str]]: ...
