"""The energy chain in the offline runner: the audit closes, the harvest stays below the road's
ceiling, the energy figures are reported (the paper's bench test: ``test_bench_rig``)."""

import numpy as np
import pytest

from suspension_regen.config import HARVEST_ONLY_CAR, resolve
from suspension_regen.simulation import simulate

REGEN = list(HARVEST_ONLY_CAR)
REGEN_METRIC_KEYS = (
    "mean_harvested_power_w",
    "harvested_energy_j",
    "actuation_energy_j",
    "net_energy_j",
    "peak_voltage_v",
    "peak_current_a",
    "peak_power_w",
    "energy_balance_error",
    "storage_final_voltage_v",
)
"""The figures every run with the energy chain reports."""


@pytest.mark.parametrize(
    "road",
    [
        ["road_profile.grade=B", "road_profile.seed=1"],
        ["road_profile.grade=B", "road_profile.seed=7", "linkage_generator.clutch=dual"],
        ["road_profile.grade=B", "road_profile.seed=3", "linkage_generator.clutch=locked"],
        [
            "road_profile.profile=sine",
            "road_profile.sine_frequency_hz=1.5",
            "road_profile.sine_amplitude_m=0.01",
        ],
        [
            "road_profile.profile=sine",
            "road_profile.sine_frequency_hz=4.0",
            "road_profile.sine_amplitude_m=0.005",
        ],
    ],
)
def test_energy_audit_closes_within_one_percent(road):
    result = simulate(resolve(None, REGEN + road + ["sim.duration_s=40.0"]))
    audit = result.audit
    assert audit is not None
    assert audit.mechanical_input_j > 50.0
    assert audit.relative_error < 0.01, audit.terms_j
    terms = audit.terms_j
    assert all(
        terms[k] >= 0.0
        for k in (
            "gear_j",
            "friction_j",
            "clutch_j",
            "copper_j",
            "diode_j",
            "load_j",
            "esr_j",
            "leakage_j",
            "shunt_j",
        )
    )
    assert result.metrics["energy_balance_error"] == audit.relative_error


ROUGH_CASES = [
    ("C", 80.0, "active_lqr", "locked"),
    ("C", 50.0, "semi_groundhook", "one_way"),
    ("D", 20.0, "energy_aware", "locked"),
    ("D", 50.0, "regen", "dual"),
    ("D", 80.0, "semi_skyhook", "one_way"),
    ("E", 20.0, "regen", "dual"),
    ("E", 20.0, "semi_skyhook", "locked"),
    ("E", 50.0, "semi_groundhook", "one_way"),
    ("E", 80.0, "semi_skyhook", "locked"),
    ("E", 80.0, "semi_groundhook", "dual"),
    ("C", 20.0, "active_skyhook", "locked"),
    ("C", 20.0, "semi_skyhook", "one_way"),
]
"""A spread of rough-road cases, with the ones whose audit failed (up to 1.5 %) before the rotor
inertia's share of the exchange was made energy-consistent."""


@pytest.mark.parametrize(("grade", "speed_kmh", "mode", "clutch"), ROUGH_CASES)
def test_the_audit_closes_on_rough_roads(grade, speed_kmh, mode, clutch):
    """Grades C to E, 20 to 80 km/h, with the linkage on its end stops and the wheel in the air
    (from D on) for much of the drive: the audit still closes within 1 %, the stops' energy in
    its own term (``bench/audit_rough.py`` prints the worst case over a larger set)."""
    overrides = [
        f"road_profile.grade={grade}",
        f"road_profile.speed_kmh={speed_kmh}",
        f"active_controller.mode={mode}",
        f"linkage_generator.clutch={clutch}",
    ]
    result = simulate(resolve(None, overrides, 10.0))
    metrics, audit = result.metrics, result.audit
    assert audit is not None
    if grade != "C":
        assert metrics["linkage_end_stop_fraction"] > 0.05
        assert metrics["wheel_lift_off_fraction"] > 0.005
        assert audit.terms_j["end_stop_j"] > 0.1 * audit.mechanical_input_j
    assert audit.relative_error < 0.01, (audit.residual_j, audit.terms_j)


def stepped_audit(overrides, duration_s, misbooked_copper_share=0.0):
    """The blocks stepped one call at a time (as the nodes step them) and their audit; with
    ``misbooked_copper_share``, the machine books that share of the energy it delivers as extra
    copper loss it never had (a ledger error the audit must show)."""
    from suspension_regen.blocks import step_count
    from suspension_regen.model.energy import audit
    from suspension_regen.model.generator import COPPER
    from suspension_regen.simulation import step_blocks

    config = resolve(None, overrides, duration_s)
    misbooked = []

    def misbook(linkage_generator, harvest):
        extra = misbooked_copper_share * abs(harvest.dc_energy_j)
        linkage_generator.ledger.electrical.values[COPPER] += extra
        misbooked.append(extra)

    done = step_blocks(config, misbook)
    return sum(misbooked), audit(
        done.linkage_input_j,
        done.linkage_generator.ledger,
        done.storage.ledger,
        step_count(config),
        done.storage.capacitor_voltage_v,
        stops_j=done.plant.end_stop_j,
    )


def test_the_inertias_repayment_leaves_every_other_ledger_to_the_audit():
    """The rotor inertia's energy defect is paid back through the linkage's force
    (``linkage_generator._repay_inertial_defect``); that reads only the inertia's own terms, so
    energy a machine books but never lost shows whole in the audit's residual, here on the
    roughest case, where the repayment does the most."""
    case = [
        "road_profile.grade=E",
        "road_profile.speed_kmh=80",
        "active_controller.mode=regen",
        "linkage_generator.clutch=locked",
    ]
    _, honest = stepped_audit(case, 5.0)
    assert honest.relative_error < 0.01
    misbooked_j, misbooked = stepped_audit(case, 5.0, misbooked_copper_share=0.5)
    assert misbooked_j > 5.0
    assert misbooked.residual_j == pytest.approx(
        honest.residual_j - misbooked_j, abs=0.05 * misbooked_j
    )


def test_audit_terms_are_each_blocks_own():
    """Stored energy is C U^2/2 at the end against the start; the load took U^2/R over the run."""
    result = simulate(resolve(None, [*REGEN, "sim.duration_s=20.0"]))
    assert result.audit is not None
    config, trace, terms = result.config, result.trace, result.audit.terms_j
    capacitance = config["rectifier_supercap.capacitance_f"]
    start, end = config["rectifier_supercap.initial_voltage_v"], trace["capacitor_voltage_v"][-1]
    assert terms["stored_change_j"] == pytest.approx(
        0.5 * capacitance * (end**2 - start**2), rel=1e-9
    )
    load = (
        np.sum(trace["bus_voltage_v"] ** 2)
        / config["rectifier_supercap.load_resistance_ohm"]
        / config["sim.rate_hz"]
    )
    assert terms["load_j"] == pytest.approx(load, rel=0.01)
    assert result.metrics["harvested_energy_j"] == pytest.approx(
        sum(terms[k] for k in ("load_j", "esr_j", "leakage_j", "shunt_j", "stored_change_j")),
        rel=0.01,
    )


@pytest.mark.parametrize(
    ("letter", "speed_kmh", "clutch"),
    [("B", 40.0, "one_way"), ("B", 60.0, "dual"), ("C", 30.0, "locked")],
)
def test_harvest_stays_below_the_roads_ceiling(letter, speed_kmh, clutch):
    keys = [
        *REGEN,
        f"road_profile.grade={letter}",
        f"road_profile.speed_kmh={speed_kmh}",
        f"linkage_generator.clutch={clutch}",
        "sim.duration_s=60.0",
    ]
    metrics = simulate(resolve(None, keys)).metrics
    assert 0.0 < metrics["mean_harvested_power_w"] < metrics["damper_power_ceiling_w"]
    assert metrics["net_energy_j"] == metrics["harvested_energy_j"] - metrics["actuation_energy_j"]
    assert metrics["actuation_energy_j"] == 0.0


def test_regen_metrics_are_reported():
    metrics = simulate(resolve(None, [*REGEN, "sim.duration_s=5.0"])).metrics
    for key in REGEN_METRIC_KEYS:
        assert key in metrics
    assert metrics["peak_voltage_v"] >= metrics["storage_final_voltage_v"] * 0.99


def test_compliant_linkage_audit_closes_on_the_road():
    result = simulate(
        resolve(
            None,
            [*REGEN, "linkage_generator.torsion_model=thin_walled_cylinder", "sim.duration_s=30.0"],
        )
    )
    assert result.audit is not None
    assert result.audit.relative_error < 0.01
    assert result.audit.terms_j["clutch_j"] == 0.0


def test_harvest_and_actuation_are_split_at_the_current_loops_own_clock():
    """The drive's bus energy changes sign inside an exchange step (the inertia compensation
    motors, the brake feeds): the harvested and actuation energies are each current-loop period's
    delivered and drawn energies, so both are at least the published steps' rectified sums, and
    their difference is still the steps' net."""
    overrides = [
        "road_profile.profile=sweep",
        "road_profile.sine_amplitude_m=0.004",
        "active_controller.mode=active_skyhook",
    ]
    result = simulate(resolve(None, overrides, 5.0))
    metrics, power = result.metrics, result.trace["bus_power_w"]
    rate_hz = metrics["rate_hz"]
    step_harvest = float(np.sum(np.maximum(power, 0.0))) / rate_hz
    step_actuation = float(np.sum(np.maximum(-power, 0.0))) / rate_hz
    assert metrics["actuation_energy_j"] > step_actuation > 0.0
    assert metrics["harvested_energy_j"] > step_harvest
    assert metrics["net_energy_j"] == pytest.approx(step_harvest - step_actuation, rel=1e-9)
