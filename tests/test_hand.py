import json
import socket

import pytest

from dvsgrasp.errors import DvsGraspError
from dvsgrasp.hand import HandController, SimulatedHand, UdpHand, parse_address


def test_simulated_hand_records_commands_in_order():
    hand = SimulatedHand()
    assert isinstance(hand, HandController)
    hand.rotate_wrist(-32.5, t_us=10)
    hand.set_grasp("pinch", t_us=10)
    assert [(c.type, c.value, c.t_us) for c in hand.commands] == [("rotate_wrist", -32.5, 10), ("set_grasp", "pinch", 10)]
    assert hand.state == {"angle_deg": -32.5, "grasp": "pinch"}


@pytest.mark.parametrize("bad", [("rotate_wrist", 90.0), ("rotate_wrist", -91), ("set_grasp", "fist")])
def test_simulated_hand_rejects_out_of_convention_commands(bad):
    hand = SimulatedHand()
    with pytest.raises(ValueError):
        getattr(hand, bad[0])(bad[1])


def test_udp_hand_sends_the_documented_schema():
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    rx.settimeout(2)
    port = rx.getsockname()[1]
    with UdpHand(f"127.0.0.1:{port}") as hand:
        hand.rotate_wrist(12.25, t_us=99)
        hand.set_grasp("tripod", t_us=99)
        a = json.loads(rx.recv(4096))
        b = json.loads(rx.recv(4096))
    rx.close()
    assert a["type"] == "rotate_wrist" and a["angle_deg"] == 12.25 and a["seq"] == 0 and a["t_us"] == 99
    assert b["type"] == "set_grasp" and b["grasp"] == "tripod" and b["seq"] == 1
    assert hand.sent == 2 and hand.failed == 0


def test_udp_hand_refused_port_is_counted_not_raised():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()  # nobody listens there now: Linux answers with ICMP port unreachable
    with UdpHand(("127.0.0.1", port)) as hand, pytest.warns(UserWarning, match="send failed"):
        for _ in range(5):
            hand.rotate_wrist(0.0)
    assert hand.sent + hand.failed == 5 and hand.failed >= 1


@pytest.mark.parametrize("text", ["localhost", "127.0.0.1:0", "127.0.0.1:99999", "no-such-host.invalid:9000"])
def test_bad_udp_address_is_one_clear_error(text):
    with pytest.raises(DvsGraspError, match="UDP address"):
        parse_address(text)


def test_parse_address_defaults_host():
    assert parse_address(":9750") == ("127.0.0.1", 9750)
