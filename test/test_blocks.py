"""The config turned into model blocks: each block's parameters come from the keys of its own
section, the passive car has no linkage and no end stops, and the chain's arrays are the blocks'
own, so the compiled loop steps the very state the blocks report."""

import dataclasses
import math

import pytest

from suspension_regen import blocks
from suspension_regen.config import resolve
from suspension_regen.model.quarter_car import QuarterCarParameters


def test_the_run_is_cut_into_exchange_periods():
    config = resolve(None, ["sim.rate_hz=500", "sim.duration_s=2.501"])
    assert blocks.period_s(config) == 1.0 / 500.0
    assert blocks.step_count(config) == 1250
    assert blocks.step_count(resolve(None, ["sim.duration_s=0.0001"])) == 1


def test_every_plant_field_with_a_key_of_its_name_takes_that_key():
    keys = ["quarter_car.body_mass_kg=410.0", "quarter_car.tire_stiffness_n_per_m=250000.0"]
    params = blocks.quarter_car_parameters(resolve(None, keys))
    assert params.body_mass_kg == 410.0
    assert params.tire_stiffness_n_per_m == 250000.0
    config = resolve(None, [])
    for field in dataclasses.fields(QuarterCarParameters):
        key = "quarter_car." + field.name
        if key in config.values and field.name != "damping_n_s_per_m":
            assert getattr(blocks.quarter_car_parameters(config), field.name) == config[key], key


def test_the_strut_damping_is_the_damper_on_the_passive_car_and_the_parasitic_one_otherwise():
    keys = ["quarter_car.damping_n_s_per_m=1500.0", "quarter_car.parasitic_damping_n_s_per_m=80.0"]
    passive = resolve(None, [*keys, "active_controller.mode=passive"])
    fed = resolve(None, [*keys, "active_controller.mode=regen"])
    assert blocks.quarter_car_parameters(passive).damping_n_s_per_m == 1500.0
    assert blocks.quarter_car_parameters(fed).damping_n_s_per_m == 80.0
    assert blocks.end_stops(passive) is None


def test_the_end_stops_sit_where_the_linkage_runs_out_of_angle():
    config = resolve(None, ["active_controller.mode=regen"])
    stops = blocks.end_stops(config)
    assert stops is not None
    low, high = blocks.linkage_installation(config).travel_range_m
    assert (stops.compression_travel_m, stops.extension_travel_m) == (low, high)
    assert low < 0.0 < high
    wider = resolve(None, ["active_controller.mode=regen", "linkage_generator.min_angle_deg=40.0"])
    assert blocks.linkage_installation(wider).travel_range_m != (low, high)


def test_angles_are_given_in_degrees_and_built_in_radians():
    config = resolve(None, ["linkage_generator.firing_angle_deg=30.0"])
    assert blocks.generator_parameters(config).firing_angle_rad == pytest.approx(math.radians(30.0))
    installation = blocks.linkage_installation(config)
    operating = config["linkage_generator.operating_angle_deg"]
    assert installation.operating_angle_rad == pytest.approx(math.radians(operating))


def test_the_strut_is_the_reduced_mass_of_body_and_wheel_unless_given():
    config = resolve(None, ["quarter_car.body_mass_kg=300.0", "quarter_car.wheel_mass_kg=60.0"])
    assert blocks.strut_mass_kg(config) == pytest.approx(50.0)
    assert blocks.build_linkage_generator(config).strut_mass_kg == pytest.approx(50.0)
    assert blocks.build_linkage_generator(config, strut_mass=math.inf).strut_mass_kg == math.inf


def test_a_rigid_linkage_is_infinitely_stiff_and_a_compliant_one_is_not():
    assert blocks.torsional_stiffness_n_m_per_rad(resolve(None, [])) == math.inf
    compliant = resolve(
        None,
        [
            "linkage_generator.torsion_model=thin_walled_cylinder",
            "linkage_generator.clutch=one_way",
            "active_controller.mode=regen",
        ],
    )
    stiffness = blocks.torsional_stiffness_n_m_per_rad(compliant)
    assert 0.0 < stiffness < math.inf


def test_the_chain_arrays_are_the_blocks_own_state():
    config = resolve(None, ["active_controller.mode=regen"])
    controller = blocks.build_controller(config)
    linkage_generator = blocks.build_linkage_generator(config)
    storage = blocks.build_rectifier_supercap(config)
    chain = blocks.chain_arrays(controller, linkage_generator, storage)
    assert len(chain) == 9
    assert chain[0] is controller.state and chain[2] is linkage_generator.state
    assert chain[7] is storage.state and chain[8] is storage.kernel_params
    linkage_generator.step(0.0, 0.05, 0.0, 40.0, 0.05, 0.0, "off")
    assert blocks.chain_arrays(controller, linkage_generator, storage)[2] is linkage_generator.state


def test_the_plant_starts_at_rest_on_the_first_road_height():
    config = resolve(None, [])
    road = blocks.build_road(config)
    first = road.step()
    plant = blocks.build_quarter_car(config, first.height_m)
    state = plant.observe(first.height_m)
    assert state.body_velocity_mps == 0.0 and state.wheel_velocity_mps == 0.0
    assert state.body_accel_mps2 == pytest.approx(0.0, abs=1e-9)
