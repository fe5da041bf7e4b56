"""The bridge's parameter panel: it lists every node's parameters of the graph, sets one live and
reports the change, and refuses a value of the wrong type."""

import asyncio
import json
import os
import time

import pytest
import websockets
from foxglove_client import PROTOCOL, bridge_address, start_run
from websockets.typing import Subprotocol

pytestmark = pytest.mark.graph


async def parameter_session(address, namespace):
    speed = f"{namespace}/road_profile.speed_kmh"
    async with websockets.connect(address, subprotocols=[Subprotocol(PROTOCOL)]) as client:
        info = json.loads(await client.recv())

        async def reply(op, request_id):
            while True:
                message = await asyncio.wait_for(client.recv(), 30)
                if isinstance(message, str):
                    parsed = json.loads(message)
                    if parsed["op"] == op and parsed.get("id", request_id) == request_id:
                        return parsed

        async def get(names, request_id):
            await client.send(
                json.dumps({"op": "getParameters", "parameterNames": names, "id": request_id})
            )
            found = await reply("parameterValues", request_id)
            return {p["name"]: p.get("value") for p in found["parameters"]}

        from suspension_regen.config import NODE_NAMES

        nodes = {f"{namespace}/{name}" for name in NODE_NAMES}
        everything: dict = {}
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:  # until every node's services are discovered
            everything = await get([], f"all-{time.monotonic()}")
            if {name.split(".", 1)[0] for name in everything} >= nodes:
                break
            await asyncio.sleep(0.5)
        before = await get([speed], "one")
        await client.send(
            json.dumps(
                {"op": "setParameters", "parameters": [{"name": speed, "value": 60.0}], "id": "s"}
            )
        )
        set_reply = await reply("parameterValues", "s")
        after = await get([speed], "two")
        await client.send(
            json.dumps(
                {"op": "setParameters", "parameters": [{"name": speed, "value": 900.0}], "id": "x"}
            )
        )
        status = await reply("status", None)
        refused = await get([speed], "three")
        return info, everything, before, set_reply, after, status, refused


def test_the_parameter_panel_lists_and_sets_the_nodes_parameters():
    namespace = f"/foxp_{os.getpid()}"
    process = start_run(namespace, "--duration", "30", "--realtime", "--set", "sim.rate_hz=100.0")
    try:
        address = bridge_address(process)
        info, everything, before, set_reply, after, status, refused = asyncio.run(
            parameter_session(address, namespace)
        )
    finally:
        process.send_signal(2)
        process.communicate(timeout=60)
    speed = f"{namespace}/road_profile.speed_kmh"
    assert "parameters" in info["capabilities"]
    assert {speed, f"{namespace}/active_controller.skyhook_damping_n_s_per_m"} <= set(everything)
    assert before == {speed: 40.0}
    assert {p["name"]: p["value"] for p in set_reply["parameters"]} == {speed: 60.0}
    assert after == {speed: 60.0}
    assert status["level"] == 2 and "speed_kmh" in status["message"]
    assert refused == {speed: 60.0}
