"""Request and response bodies of the scoring service (pydantic; the OpenAPI schema comes from them).

Every number a client sends is a strict, finite JSON number: strings, booleans, NaN and
±Infinity (which Python's JSON reader would otherwise accept) are refused with a 422 naming
the field. Unknown fields are refused too, so a misspelt option is never silently ignored.
Nothing in a request names a file: models and objects are chosen by the names the service
was started with.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

__all__ = [
    "Candidate", "Coordinate", "Dropped", "ErrorBody", "Health", "Joint", "ModelInfo", "Ranked", "RankRequest",
    "RankResponse", "ScoreRequest", "ScoreResponse", "Value",
]

#: A finite JSON number within ±1e100 (an integer is accepted as a float). No metric comes near
#: the bound; past it a model's standardised inputs, their squares and kernel distances could
#: overflow to inf.
Value = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-1e100, le=1e100)]

#: [m] A pose coordinate: within 10 m of the object's origin (further is no grasp of it).
Coordinate = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-10.0, le=10.0)]

#: [rad or m] A joint value (spread, preshape): within ±10, beyond any hand's range.
Joint = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=-10.0, le=10.0)]

_NAME = Field(default=None, min_length=1, max_length=200,
              description="A served model's name (default: the first given).")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class ScoreRequest(_Strict):
    """Rows of metric values to score, each an object keyed by the model's feature names."""

    model: str | None = _NAME
    rows: list[dict[str, Value]] = Field(
        min_length=1, description="Rows to score; each holds exactly the model's features (GET /v1/models/{name}).",
        json_schema_extra={"examples": [[{"equilateralness": 0.79, "grasp_volume": 254.9}]]})


class ScoreResponse(BaseModel):
    """Scores in request order, one array entry per row."""

    model: str
    version: str = Field(description="The model file's version (sha256 prefix); equal versions score identically.")
    decision_threshold: float | None = Field(description="P(good) at or above which a row is good (null: never).")
    p_good: list[float] = Field(description="P(good) in [0, 1].")
    latent_mean: list[float] = Field(description="The GP's latent mean.")
    latent_var: list[float] = Field(description="The GP's latent variance (>= 0).")
    good: list[bool] = Field(description="p_good >= decision_threshold.")


class Candidate(_Strict):
    """A candidate grasp: the hand pose in the object frame (position [m], unit quaternion w-x-y-z)."""

    id: str = Field(min_length=1, max_length=200)
    position: Annotated[list[Coordinate], Field(min_length=3, max_length=3)] = Field(
        description="[m] x, y, z, each within ±10.")
    quaternion: Annotated[list[Value], Field(min_length=4, max_length=4)] = Field(
        description="w, x, y, z; normalised when within 10 % of unit norm.")
    spread: Joint = Field(default=0.0, description="[rad] spread angle (0 for hands without spread).")
    preshape: Annotated[list[Joint], Field(max_length=32)] | None = Field(
        default=None, description="Values of the hand's preshape joints [rad or m]; null: open.")


class RankRequest(_Strict):
    """Candidate grasps of one registered object to close, measure and score."""

    model: str | None = _NAME
    object: str = Field(min_length=1, max_length=200, description="An object registered at start-up.")
    hand: str | None = Field(default=None, min_length=1, max_length=200,
                             description="A hand registered at start-up (default: the first).")
    top_k: int | None = Field(default=None, ge=1, strict=True, description="Return the best k (default: all).")
    candidates: list[Candidate] = Field(min_length=1)


class Ranked(BaseModel):
    """A scored candidate."""

    id: str
    rank: int = Field(description="1 = highest P(good).")
    p_good: float
    latent_mean: float
    latent_var: float
    good: bool


class Dropped(BaseModel):
    """A candidate that could not be scored, and why (infeasible preshape, no contact, ...)."""

    id: str
    reason: str


class RankResponse(BaseModel):
    """Scored candidates by decreasing P(good) (ties keep request order), and the ones dropped."""

    model: str
    version: str
    object: str
    hand: str
    n_candidates: int
    ranked: list[Ranked]
    dropped: list[Dropped]


class ModelInfo(BaseModel):
    """A served model (``GET /v1/models/{name}``)."""

    name: str
    version: str
    file: str
    features: list[str]
    decision_threshold: float | None
    target_fpr: float | None
    label_threshold: float | None
    training: dict[str, str | int]
    steps: list[str]
    format_version: int
    grasplab_version: str
    loaded_at: float
    reload_error: str


class Health(BaseModel):
    """Liveness: the process answers and how many models and objects it serves."""

    status: str
    models: int
    objects: int


class ErrorBody(BaseModel):
    """An error answer: ``detail`` is a message, or for 422 a list of ``{loc, msg, type}``."""

    detail: str | list[dict]
