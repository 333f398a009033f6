"""The request and response bodies of the HTTP API, as pydantic models (they make its OpenAPI schema).

Every bound here is a refusal with 422 and the reason; the planner itself checks the rest.
"""

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

from nets.dataset_rules import plain_decimal_text

from nets.workshop.species import SPECIES
from planner.panel import PLANNERS
from targets.board import Board
from targets.heightfield import MIN_PIXEL_MM
from targets.metrics import REGION_TOLERANCE_MM
from targets.patterns import PATTERNS

MAX_PIXEL_MM = 5.0
MAX_BOARD_MM = 2000.0
MAX_THICKNESS_MM = 500.0
MAX_DEPTH_MM = 100.0
# JSON numbers only: no "5" for 5 and no true for 1, as the command line's plan reader refuses them.
_STRICT = ConfigDict(extra="forbid", allow_inf_nan=False, strict=True)


class BoardOptions(BaseModel):
    """The board (mm, degrees); default 300 x 200 x 40 mm lime, grain along x."""

    model_config = _STRICT
    length_mm: float = Field(300.0, gt=0, le=MAX_BOARD_MM)
    width_mm: float = Field(200.0, gt=0, le=MAX_BOARD_MM)
    thickness_mm: float = Field(40.0, gt=0, le=MAX_THICKNESS_MM)
    grain_direction_deg: float = Field(0.0, ge=0, lt=360, description="heading that cuts with the grain")
    species: Literal[tuple(SPECIES)] = "lime"

    def board(self) -> Board:
        return Board(**self.model_dump())


class PlanOptions(BaseModel):
    """How to plan, for a pattern or an uploaded file (contract 3's options)."""

    model_config = _STRICT
    # The targets' own pixel floor, checked first: a finer pixel was refused as a grid of 300-digit cells.
    pixel_mm: float | None = Field(None, ge=MIN_PIXEL_MM, le=MAX_PIXEL_MM,
                                   description="grid pixel size (mm); patterns default to 0.5, meshes need it")
    depth_mm: float | None = Field(None, le=MAX_DEPTH_MM, json_schema_extra={"exclusiveMinimum": REGION_TOLERANCE_MM},
                                   description="a pattern's depth, or the depth of black in a PNG (mm); more than "
                                               f"the {REGION_TOLERANCE_MM:g} mm region tolerance")
    planner: Literal[PLANNERS] = "learned"
    board: BoardOptions | None = None

    @field_validator("depth_mm")
    @classmethod
    def _deeper_than_the_region(cls, value):
        """A target no deeper than the region tolerance has no pixel in its region: a job for nothing."""
        if value is not None and not value > REGION_TOLERANCE_MM:
            raise ValueError(f"must be more than {REGION_TOLERANCE_MM:g} mm, the region tolerance "
                             "(targets/metrics.py): no pixel of a shallower target is deep enough to carve")
        return value


class PatternRequest(PlanOptions):
    """``POST /plans`` with a JSON body: plan a built-in pattern."""

    pattern: Literal[tuple(sorted(PATTERNS))]


class UploadOptions(PlanOptions):
    """The form fields of ``POST /plans`` with a file (multipart); ``board`` is a JSON object in text.

    Form fields are text, so this model reads numbers from text, as ASCII decimals only (no
    ``1_0``, no fullwidth digits, which Python's ``float`` would take); the board, JSON, stays strict.
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, strict=False)   # text in; the board stays strict
    invert: bool = Field(False, description="PNG only: black is the surface, white the full depth")

    @field_validator("invert", mode="before")
    @classmethod
    def _boolean_text(cls, value):
        # pydantic's lax mode reads yes, on, y, 1 as true; a form field says true or false (JSON's words,
        # or Python's True and False, as a Grasshopper script's str(True) sends them)
        if isinstance(value, str):
            if value.lower() not in ("true", "false"):
                raise ValueError("must be true or false")   # the detail adds "(got ...)", as for every field
            return value.lower() == "true"
        return value

    @field_validator("pixel_mm", "depth_mm", mode="before")
    @classmethod
    def _decimal_text(cls, value):
        if isinstance(value, str) and not plain_decimal_text((value,)):
            raise ValueError("must be a number written in ASCII decimal digits, e.g. 0.5")
        return value


class JobAccepted(BaseModel):
    job: str = Field(description="the job's id: 32 hex digits")
    status: str
    status_url: str


class JobView(BaseModel):
    job: str
    status: Literal["queued", "running", "done", "failed", "timeout"]
    planner: str
    target: str = Field(description="pattern:NAME, or the uploaded file's format")
    submitted_at: str = Field(description="ISO 8601, UTC")
    run_s: float | None = Field(description="seconds spent planning so far; null while queued")
    error: str | None = Field(description="why it failed or timed out, in one line")
    links: dict[str, str] | None = Field(description="the result endpoints, once done")


class Health(BaseModel):
    status: Literal["ok"]
    version: str
    jobs: dict[str, int] = Field(description="jobs kept in memory, by status")


class ErrorBody(BaseModel):
    detail: str = Field(description="the reason, in one line")


#: Every error status the API answers with, and when.
ERRORS = {404: "no such job: an unknown id, or one forgotten (the service keeps the most recent jobs)",
          409: "the job has not finished yet: poll GET /jobs/{id}",
          413: "the upload is larger than the service's limit",
          422: "an invalid request or target, or a plan that cannot be evaluated or written as RAPID",
          503: "the job queue is full: try again after Retry-After seconds",
          504: "the job ran past its time limit and was stopped"}


def error_responses(*codes: int) -> dict:
    """OpenAPI ``responses`` for the given error statuses."""
    return {code: {"model": ErrorBody, "description": ERRORS[code]} for code in codes}


def validation_message(errors) -> str:
    """Pydantic's errors (``ValidationError.errors()``) in one line: each field, what is wrong, the value.

    Examples
    --------
    >>> from pydantic import ValidationError
    >>> try:
    ...     PatternRequest(pattern="rosette", pixel_mm=0)
    ... except ValidationError as error:
    ...     print(validation_message(error.errors()))
    pixel_mm: Input should be greater than or equal to 0.01 (got 0)
    """
    parts = []
    for item in errors:
        where = ".".join(_key(key) for key in item["loc"]) or "body"
        value = item.get("input")
        shown = repr(value) if len(repr(value)) <= 60 else repr(value)[:57] + "..."
        given = "" if item["type"] == "missing" or isinstance(value, dict) else f" (got {shown})"
        parts.append(f"{where}: {item['msg']}{given}")
    return "; ".join(parts)


def _key(key) -> str:
    """A field's name as a message shows it: a client's made-up key is quoted, so that a line break or
    control character in it cannot break the one-line message."""
    text = str(key)
    return text if isinstance(key, int) or text.isidentifier() else repr(text[:40])
