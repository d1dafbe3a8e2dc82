"""The service's JSON shapes, declared once: FastAPI validates every body against them and /docs shows them.

Every number is finite (``allow_inf_nan=False``) and every object refuses
fields it does not know (``extra="forbid"``), so a typo is a 422 rather
than a silently ignored setting.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

__all__ = [
    "Point",
    "RequestIn",
    "RequestBatch",
    "Settings",
    "ManualClock",
    "RealClock",
    "DayCreate",
    "Admission",
    "DayCreated",
    "Counts",
    "DayStatus",
    "RequestState",
    "StopOut",
    "VehiclePlan",
    "PlanOut",
    "ClockIn",
    "Admissions",
]

Finite = Annotated[float, Field(allow_inf_nan=False)]
#: request ids are the client's own; SQLite stores them as 64-bit integers
RequestId = Annotated[int, Field(ge=0, le=2**63 - 1)]
Algorithm = Literal["2mpso", "memso", "greedy", "hgs", "auto"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Point(_Strict):
    x: Finite
    y: Finite


class RequestIn(_Strict):
    """A customer request as the order system posts it, with the client's own id."""

    id: RequestId
    x: Finite
    y: Finite
    demand: Annotated[float, Field(ge=0, allow_inf_nan=False)]
    service: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.0


class RequestBatch(_Strict):
    requests: Annotated[list[RequestIn], Field(min_length=1, max_length=10_000)]


class Settings(_Strict):
    """Simulation settings; unset ones keep the algorithm's published defaults."""

    slices: Annotated[int, Field(ge=1, le=10_000)] | None = None
    cutoff: Annotated[float, Field(ge=0, lt=1)] | None = None
    advance: Annotated[float, Field(ge=0, le=1)] | None = None
    budget: Annotated[int, Field(ge=0, le=10**9)] | None = None
    dispatch: Literal["early", "late"] | None = None
    time_limit: Annotated[float, Field(gt=0, le=86_400, allow_inf_nan=False)] | None = Field(
        None, description="seconds of wall time per slice (real clock), on top of the evaluation budget"
    )


class ManualClock(_Strict):
    mode: Literal["manual"]


class RealClock(_Strict):
    mode: Literal["real"]
    speed: Annotated[float, Field(gt=0, le=1e6, allow_inf_nan=False)] = Field(
        1.0, description="day time units per second of wall time"
    )


Clock = Annotated[ManualClock | RealClock, Field(discriminator="mode")]


class DayCreate(_Strict):
    """A new working day: the depot and fleet, the settings, the algorithm, the clock, the requests known."""

    name: Annotated[str, Field(max_length=200)] | None = None
    depot: Point
    capacity: Annotated[float, Field(gt=0, allow_inf_nan=False)]
    day_length: Annotated[float, Field(gt=0, allow_inf_nan=False)]
    area: Annotated[list[Finite], Field(min_length=4, max_length=4)] | None = Field(
        None, description="service area [xmin, ymin, xmax, ymax], for the morning features of 'auto'"
    )
    settings: Settings = Field(default_factory=lambda: Settings())
    algorithm: Algorithm = "greedy"
    seed: Annotated[int, Field(ge=0, le=2**32 - 1)] = 1
    clock: Clock = Field(default_factory=lambda: ManualClock(mode="manual"))
    requests: Annotated[list[RequestIn], Field(max_length=10_000)] = Field(default_factory=list)

    @model_validator(mode="after")
    def _check(self) -> DayCreate:
        if self.area is not None and not (self.area[0] < self.area[2] and self.area[1] < self.area[3]):
            raise ValueError("area must be [xmin, ymin, xmax, ymax] with xmin < xmax and ymin < ymax")
        ids = [r.id for r in self.requests]
        if len(set(ids)) != len(ids):
            raise ValueError("the known requests repeat an id")
        return self


class Accepted(BaseModel):
    request: int
    status: Literal["accepted"]
    slice: int = Field(description="the slice whose planning reveals it")


class Rejected(BaseModel):
    request: int
    status: Literal["rejected"]
    reason: str = Field(description="why, in one sentence")


Admission = Annotated[Accepted | Rejected, Field(discriminator="status")]


class Admissions(BaseModel):
    admissions: list[Admission]


class DayCreated(BaseModel):
    id: str
    algorithm: str
    choice: dict[str, Any] | None = Field(None, description="'auto' only: prediction, features, model_source")
    admissions: list[Admission]


class Counts(BaseModel):
    pending: int
    committed: int
    served: int
    rejected: int


class DayStatus(BaseModel):
    id: str
    name: str
    time: float
    day_length: float = Field(description="the end of the day T")
    slice: int = Field(description="the next slice to be planned (n_slices once closed)")
    n_slices: int
    algorithm: str
    choice: dict[str, Any] | None
    closed: bool
    counts: Counts
    distance_committed: float


class RequestState(BaseModel):
    id: int
    x: float
    y: float
    demand: float
    service: float
    posted: float
    state: Literal["known", "pending", "committed", "served", "rejected"]
    slice: int | None
    reason: str | None = None


class StopOut(BaseModel):
    request: int
    depart: float
    arrival: float


class VehiclePlan(BaseModel):
    vehicle: int
    committed: list[StopOut]
    tentative: list[int]
    position: Point


class PlanOut(BaseModel):
    time: float
    depot: Point
    vehicles: list[VehiclePlan]


class ClockIn(_Strict):
    time: Annotated[float, Field(ge=0, allow_inf_nan=False)]
