"""The compiled loop that composes a corner (``model.chain.run_steps``, what ``simulate`` runs)
equals the same blocks stepped one call at a time from Python, as the nodes step them, in every
kind of corner: the work the suspension did on the linkage, each block's ledger and the bus's
final voltage."""

import pytest

from suspension_regen.config import resolve
from suspension_regen.convergence import METRICS as PHYSICS
from suspension_regen.simulation import simulate, step_blocks

CORNERS = {
    "energy-aware on grade C": ["road_profile.grade=C", "road_profile.speed_kmh=60.0"],
    "regen, one-way clutch, bump": [
        "road_profile.profile=bump",
        "active_controller.mode=regen",
        "linkage_generator.clutch=one_way",
    ],
    "active skyhook, sweep": [
        "road_profile.profile=sweep",
        "active_controller.mode=active_skyhook",
    ],
}


@pytest.mark.parametrize("overrides", CORNERS.values(), ids=CORNERS.keys())
def test_the_compiled_loop_equals_the_blocks_stepped_from_python(overrides):
    config = resolve(None, overrides, 2.0)
    compiled = simulate(config)
    stepped = step_blocks(config)
    assert compiled.audit is not None
    assert compiled.audit.mechanical_input_j - stepped.plant.end_stop_j == pytest.approx(
        stepped.linkage_input_j, rel=1e-12
    )
    ledger = stepped.linkage_generator.ledger
    assert compiled.audit.terms_j["copper_j"] == pytest.approx(
        ledger.electrical.copper_j, rel=1e-12
    )
    assert compiled.audit.terms_j["gear_j"] == pytest.approx(ledger.gear_j, rel=1e-12)
    assert compiled.audit.terms_j["load_j"] == pytest.approx(
        stepped.storage.ledger.load_j, rel=1e-12
    )
    assert compiled.audit.final_capacitor_voltage_v == pytest.approx(
        stepped.storage.capacitor_voltage_v, rel=1e-13
    )


@pytest.mark.parametrize(
    "overrides",
    [
        ["road_profile.speed_kmh=30.0"],
        ["road_profile.speed_kmh=60.0"],
        ["active_controller.mode=semi_groundhook"],
        ["active_controller.mode=active_skyhook"],
        ["active_controller.mode=regen", "linkage_generator.clutch=one_way"],
    ],
    ids=[
        "Table 3, 30 km/h",
        "Table 3, 60 km/h",
        "semi-active groundhook",
        "active skyhook",
        "regen, one-way clutch",
    ],
)
def test_the_pipelined_exchange_gives_the_sequential_ones_physics(overrides):
    """Where the plant keeps its phase over the steps, the plant's prediction corrected with the
    linkage's force is the state the sequential exchange hands on, and the law's gradient carries
    the command over the controller's one-sample delay: the two exchanges agree to 0.1 %, and
    their energy audits close alike."""
    sequential = simulate(resolve(None, overrides, 10.0)).metrics
    pipelined = simulate(resolve(None, [*overrides, "sim.exchange=pipelined"], 10.0)).metrics
    for key in PHYSICS:
        assert pipelined[key] == pytest.approx(sequential[key], rel=1e-3, abs=1e-9), key
    assert abs(pipelined["energy_balance_error"] - sequential["energy_balance_error"]) < 1e-5
