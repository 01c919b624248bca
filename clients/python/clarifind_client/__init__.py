"""Client for the clarifind dialogue service (`clarifind serve`), standard library only.

A robot's task manager starts a :class:`Session` with the person's words, relays
``session.question`` to them, and passes their reply to :meth:`Session.answer` until
``session.result`` holds the ranked rooms and places.
"""

from __future__ import annotations

import json
import urllib.error
import urllib.request
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

__all__ = [
    "AnswerNotUnderstood",
    "ClarifindError",
    "Client",
    "Question",
    "Result",
    "Session",
]

DEFAULT_URL = "http://127.0.0.1:8080"


class ClarifindError(Exception):
    """An error answer from the service: its HTTP status and message."""

    def __init__(self, status: int, message: str, accepted: Optional[List[str]] = None):
        super().__init__(f"{status}: {message}")
        self.status = status
        self.message = message
        self.accepted = accepted or []


class AnswerNotUnderstood(ClarifindError):
    """The answer fits no value of the question; ``accepted`` lists the values. The
    session is unchanged: ask the person again."""


@dataclass(frozen=True)
class Question:
    """What the robot should ask: ``text`` to say, ``choices`` it understands."""

    type: str
    text: str
    choices: List[str]
    stage: str
    confidence: float
    #: In the location stage, the room decided on, as (name, confidence): the robot may
    #: head there while it asks where in it. ``None`` in the room stage.
    room: Optional[Tuple[str, float]] = None


@dataclass(frozen=True)
class Result:
    """Rooms and locations, most probable first, as (name, probability)."""

    rooms: List[Tuple[str, float]]
    locations: List[Tuple[str, float]]
    questions_asked: int

    @property
    def room(self) -> str:
        return self.rooms[0][0]

    @property
    def location(self) -> str:
        return self.locations[0][0]


def _result(done: Dict[str, Any]) -> Result:
    return Result(
        rooms=[(str(r[0]), float(r[1])) for r in done["rooms"]],
        locations=[(str(r[0]), float(r[1])) for r in done["locations"]],
        questions_asked=int(done["questions_asked"]),
    )


class Client:
    """One service endpoint. Thread-safe: it holds no connection state."""

    def __init__(self, base_url: str = DEFAULT_URL, timeout: float = 10.0):
        self.base_url = base_url.rstrip("/")
        self.timeout = timeout

    def _call(self, method: str, path: str, body: Optional[Dict[str, Any]] = None) -> Any:
        data = None if body is None else json.dumps(body).encode("utf-8")
        req = urllib.request.Request(
            self.base_url + path,
            data=data,
            method=method,
            headers={"content-type": "application/json", "accept": "application/json"},
        )
        try:
            with urllib.request.urlopen(req, timeout=self.timeout) as r:
                raw = r.read()
        except urllib.error.HTTPError as e:
            raw = e.read()
            try:
                err = json.loads(raw)
                message, accepted = err.get("error", ""), err.get("accepted")
            except ValueError:
                message, accepted = raw.decode("utf-8", "replace"), None
            cls = AnswerNotUnderstood if e.code == 422 and accepted else ClarifindError
            raise cls(e.code, message, accepted) from None
        except urllib.error.URLError as e:
            raise ClarifindError(0, f"cannot reach {self.base_url}: {e.reason}") from None
        return json.loads(raw) if raw else None

    def start(
        self,
        description: str,
        theta: Optional[float] = None,
        max_questions: Optional[int] = None,
        policy: Optional[str] = None,
        seed: Optional[int] = None,
        ruled_out: Optional[Dict[str, Union[str, Sequence[str]]]] = None,
    ) -> "Session":
        """Starts a dialogue about the object the person described. ``ruled_out`` names
        what the object is not besides what the description says (type -> value or
        values: the rooms already searched)."""
        options = {
            k: v
            for k, v in (
                ("theta", theta),
                ("max_questions", max_questions),
                ("policy", policy),
                ("seed", seed),
                ("ruled_out", _features(ruled_out) if ruled_out else None),
            )
            if v is not None
        }
        body: Dict[str, Any] = {"description": description}
        if options:
            body["options"] = options
        return Session(self, self._call("POST", "/v1/sessions", body))

    def predict(
        self,
        features: Dict[str, Union[str, Sequence[str]]],
        ruled_out: Optional[Dict[str, Union[str, Sequence[str]]]] = None,
    ) -> Result:
        """Ranks rooms and locations for known features, without questions; values in
        ``ruled_out`` (the rooms already searched) get no probability."""
        body: Dict[str, Any] = {"features": _features(features)}
        if ruled_out:
            body["ruled_out"] = _features(ruled_out)
        return _result(self._call("POST", "/v1/predict", body)["done"])

    def health(self) -> Dict[str, Any]:
        return self._call("GET", "/healthz")


def _features(features: Dict[str, Union[str, Sequence[str]]]) -> Dict[str, Any]:
    """type -> a value name or a list of them, as the server reads it."""
    return {k: v if isinstance(v, str) else list(v) for k, v in features.items()}


@dataclass
class Session:
    """One dialogue. ``question`` is what to ask now (``None`` once finished);
    ``result`` is set when it is."""

    client: Client
    _body: Dict[str, Any] = field(repr=False)

    @classmethod
    def start(cls, description: str, base_url: str = DEFAULT_URL, **options: Any) -> "Session":
        return Client(base_url).start(description, **options)

    @property
    def id(self) -> str:
        return str(self._body["session"])

    @property
    def understood(self) -> List[Dict[str, Any]]:
        """The features read from the description (type, value, the words)."""
        return list(self._body.get("understood", []))

    @property
    def ruled_out(self) -> List[Dict[str, Any]]:
        """What the description says the object is not ("not in the kitchen"): kept out
        of the predictions, never used as evidence (type, value, the words)."""
        return list(self._body.get("ruled_out", []))

    @property
    def also(self) -> List[str]:
        """After :meth:`answer`: what else the answer said and was taken as evidence, as
        ``"type=value"`` (``"room=kitchen"`` for "in the kitchen"); when the answer named no
        value of the asked type, these stood in for it. Empty otherwise."""
        return list(self._body.get("also", []))

    @property
    def also_ruled_out(self) -> List[str]:
        """After :meth:`answer`: what the answer said the object is not ("not in the
        kitchen"), ruled out, as ``"type=value"``. Empty otherwise."""
        return list(self._body.get("also_ruled_out", []))

    @property
    def read_as(self) -> Optional[str]:
        """After :meth:`answer`: how a thing no word list names was read as the answer's
        value (``'"mop" as broom by WordNet kin'``); ``None`` otherwise."""
        return self._body.get("read_as")

    @property
    def question(self) -> Optional[Question]:
        ask = self._body["next"].get("ask")
        if ask is None:
            return None
        return Question(
            type=ask["type"],
            text=ask["question"],
            choices=list(ask["choices"]),
            stage=ask["stage"],
            confidence=float(ask["confidence"]),
            room=(
                (ask["room"]["name"], float(ask["room"]["confidence"]))
                if ask.get("room")
                else None
            ),
        )

    @property
    def result(self) -> Optional[Result]:
        done = self._body["next"].get("done")
        return None if done is None else _result(done)

    @property
    def done(self) -> bool:
        return self.result is not None

    def answer(self, text: str) -> "Session":
        """Sends the person's answer in their own words ("it's dirty", "don't know").
        Raises :class:`AnswerNotUnderstood` when it fits no value; the session is then
        unchanged."""
        self._body = self.client._call("POST", f"/v1/sessions/{self.id}/answer", {"answer": text})
        return self

    def transcript(self) -> List[Dict[str, Any]]:
        """The questions and answers so far, as the service stores them."""
        return list(self.client._call("GET", f"/v1/sessions/{self.id}")["transcript"])

    def delete(self) -> None:
        self.client._call("DELETE", f"/v1/sessions/{self.id}")
