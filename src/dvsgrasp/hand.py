"""The prosthesis interface: what the pipeline tells a hand to do.

A :class:`HandController` takes two commands, in this order, once per approach:
``rotate_wrist(angle_deg)`` then ``set_grasp(grasp)``. Two controllers ship:

- :class:`SimulatedHand` records the commands with their timestamps (tests, the demo);
- :class:`UdpHand` sends each command as one JSON datagram to an external controller.

UDP message schema (one UTF-8 JSON object per datagram)::

    {"type": "rotate_wrist", "angle_deg": -32.5, "seq": 0, "t_us": 113512345, "sent_unix_s": 1765761234.5}
    {"type": "set_grasp",    "grasp": "pinch",   "seq": 1, "t_us": 113512345, "sent_unix_s": 1765761234.5}

``angle_deg`` follows the package convention (degrees from the sensor's +y axis, counter-clockwise positive,
in [−90, 90)); ``grasp`` is one of ``"power"``, ``"pinch"``, ``"tripod"``; ``seq`` counts messages from 0 per
controller; ``t_us`` is the event time (µs, the recording's clock) of the window that completed the decision.
"""

from __future__ import annotations

import json
import socket
import time
import warnings
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from .errors import DvsGraspError
from .grasp import GRASPS

__all__ = ["HandController", "HandCommand", "SimulatedHand", "UdpHand", "parse_address"]


@runtime_checkable
class HandController(Protocol):
    """What a prosthetic hand must offer the pipeline."""

    def rotate_wrist(self, angle_deg: float, t_us: int | None = None) -> None:
        """Turn the wrist so that the hand's grasp axis lies at ``angle_deg`` (package convention)."""

    def set_grasp(self, grasp: str, t_us: int | None = None) -> None:
        """Pre-shape the hand for ``grasp`` ("power", "pinch" or "tripod")."""


@dataclass(frozen=True)
class HandCommand:
    """One command as a hand received it."""

    type: str  # "rotate_wrist" or "set_grasp"
    value: Any  # the angle in degrees, or the grasp name
    t_us: int | None  # event time of the window that completed the decision
    wall_s: float  # time.time() when the command was given

    def to_message(self, seq: int) -> dict[str, Any]:
        key = "angle_deg" if self.type == "rotate_wrist" else "grasp"
        return {"type": self.type, key: self.value, "seq": seq, "t_us": self.t_us, "sent_unix_s": self.wall_s}


def _check_command(kind: str, value: Any) -> Any:
    if kind == "rotate_wrist":
        angle = float(value)
        if not -90.0 <= angle < 90.0:
            raise ValueError(f"rotate_wrist: angle_deg {angle} outside [-90, 90)")
        return round(angle, 3)
    if value not in GRASPS:
        raise ValueError(f"set_grasp: unknown grasp {value!r}, expected one of {GRASPS}")
    return value


@dataclass
class SimulatedHand:
    """A hand that only remembers what it was told (``commands``, in order)."""

    commands: list[HandCommand] = field(default_factory=list)

    def rotate_wrist(self, angle_deg: float, t_us: int | None = None) -> None:
        self.commands.append(HandCommand("rotate_wrist", _check_command("rotate_wrist", angle_deg), t_us, time.time()))

    def set_grasp(self, grasp: str, t_us: int | None = None) -> None:
        self.commands.append(HandCommand("set_grasp", _check_command("set_grasp", grasp), t_us, time.time()))

    @property
    def state(self) -> dict[str, Any]:
        """The wrist angle and grasp the hand is in now (``None`` before any command)."""
        out: dict[str, Any] = {"angle_deg": None, "grasp": None}
        for c in self.commands:
            out["angle_deg" if c.type == "rotate_wrist" else "grasp"] = c.value
        return out


def parse_address(text: str) -> tuple[str, int]:
    """``"HOST:PORT"`` (or ``":PORT"``, host 127.0.0.1) → ``(host, port)``.

    Raises
    ------
    DvsGraspError
        The text is not HOST:PORT with a port in 1..65535, or the host cannot be resolved.
    """
    host, sep, port_text = text.rpartition(":")
    if not sep or not port_text.isdigit() or not 0 < int(port_text) < 65536:
        raise DvsGraspError(f"UDP address {text!r}: expected HOST:PORT with a port in 1..65535")
    host = host.strip("[]") or "127.0.0.1"
    try:
        socket.getaddrinfo(host, int(port_text), type=socket.SOCK_DGRAM)
    except socket.gaierror as exc:
        raise DvsGraspError(f"UDP address {text!r}: cannot resolve host {host!r} ({exc.strerror})") from None
    return host, int(port_text)


class UdpHand:
    """Send every command as a JSON datagram to ``address`` (default 127.0.0.1:9750).

    UDP has no delivery guarantee; a send that fails (no route, a refusing port reported by the OS) is counted in
    ``failed`` and warned about once — the pipeline goes on, since a hand must not stall on a missing listener.
    Every command is also kept in ``commands`` like :class:`SimulatedHand`.
    """

    def __init__(self, address: str | tuple[str, int] = ("127.0.0.1", 9750)) -> None:
        self.address = parse_address(address) if isinstance(address, str) else (address[0], int(address[1]))
        family = socket.getaddrinfo(*self.address, type=socket.SOCK_DGRAM)[0][0]
        self._sock = socket.socket(family, socket.SOCK_DGRAM)
        self._sock.connect(self.address)  # connected: the OS reports a refusing port on later sends
        self.commands: list[HandCommand] = []
        self.sent = 0
        self.failed = 0

    def _send(self, command: HandCommand) -> None:
        self.commands.append(command)
        payload = json.dumps(command.to_message(self.sent + self.failed)).encode()
        try:
            self._sock.send(payload)
            self.sent += 1
        except OSError as exc:
            self.failed += 1
            if self.failed == 1:
                warnings.warn(f"UDP {self.address[0]}:{self.address[1]}: send failed ({exc.strerror or exc}); "
                              "commands are counted as failed and the pipeline goes on", stacklevel=3)

    def rotate_wrist(self, angle_deg: float, t_us: int | None = None) -> None:
        self._send(HandCommand("rotate_wrist", _check_command("rotate_wrist", angle_deg), t_us, time.time()))

    def set_grasp(self, grasp: str, t_us: int | None = None) -> None:
        self._send(HandCommand("set_grasp", _check_command("set_grasp", grasp), t_us, time.time()))

    def close(self) -> None:
        self._sock.close()

    def __enter__(self) -> "UdpHand":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
