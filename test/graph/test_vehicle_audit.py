"""Which of a corner's nodes a vehicle's own nodes stand in for."""

from suspension_regen.graph.vehicle_audit import vehicle_stand_ins


def test_a_body_stands_in_for_the_plants_and_a_shared_bus_for_the_buses():
    assert vehicle_stand_ins(False, False) == {}
    assert vehicle_stand_ins(True, False) == {"quarter_car": "/vehicle/full_car"}
    assert vehicle_stand_ins(True, True) == {
        "quarter_car": "/vehicle/full_car",
        "rectifier_supercap": "/vehicle/rectifier_supercap",
    }
