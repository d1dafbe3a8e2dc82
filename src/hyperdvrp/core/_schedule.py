"""The executed schedule: what every vehicle did during the day, and its JSON form."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

__all__ = ["Stop", "Route", "Rejection", "Schedule"]


@dataclass(frozen=True)
class Stop:
    """One served request: arrival at its location and start of its service."""

    request: int
    arrival: float
    start: float

    def to_dict(self) -> dict:
        return {"request": self.request, "arrival": self.arrival, "start": self.start}


@dataclass(frozen=True)
class Route:
    """One vehicle's day: leaves the depot at ``depart``, is back at ``return_time``."""

    depart: float
    return_time: float
    load: float
    distance: float
    stops: tuple[Stop, ...]

    @property
    def requests(self) -> list[int]:
        return [s.request for s in self.stops]

    def to_dict(self) -> dict:
        return {
            "depart": self.depart,
            "return": self.return_time,
            "load": self.load,
            "distance": self.distance,
            "stops": [s.to_dict() for s in self.stops],
        }

    @classmethod
    def from_dict(cls, d: dict) -> Route:
        return cls(
            depart=float(d["depart"]),
            return_time=float(d["return"]),
            load=float(d["load"]),
            distance=float(d["distance"]),
            stops=tuple(Stop(int(s["request"]), float(s["arrival"]), float(s["start"])) for s in d["stops"]),
        )


@dataclass(frozen=True)
class Rejection:
    """A request refused at its reveal ``time`` because no vehicle could serve it; ``reason`` says why."""

    request: int
    time: float
    reason: str

    def to_dict(self) -> dict:
        return {"request": self.request, "time": self.time, "reason": self.reason}

    @classmethod
    def from_dict(cls, d: dict) -> Rejection:
        return cls(int(d["request"]), float(d["time"]), str(d["reason"]))


@dataclass(frozen=True)
class Schedule:
    """All routes of a day and the requests refused; the cost is the total distance travelled."""

    routes: tuple[Route, ...] = field(default_factory=tuple)
    rejected: tuple[Rejection, ...] = field(default_factory=tuple)

    @property
    def total_distance(self) -> float:
        return float(sum(r.distance for r in self.routes))

    @property
    def vehicles(self) -> int:
        return sum(1 for r in self.routes if r.stops)

    def to_list(self) -> list[dict]:
        return [r.to_dict() for r in self.routes]

    @classmethod
    def from_list(cls, routes: Sequence[dict], rejected: Sequence[dict] = ()) -> Schedule:
        return cls(tuple(Route.from_dict(r) for r in routes), tuple(Rejection.from_dict(r) for r in rejected))
