"""Write ``test/data/reference_traces.npz``: the traces of a fixed set of runs (every column, every
tenth step of 2 s at 1 kHz) and the bench rig's Table 2 points, as the implementation that writes
it computes them. ``test_reference_traces.py`` compares the current implementation with them, so
a rewrite of a block (issue 12's compiled kernels) is checked column by column. And
``test/data/full_car_reference.json``: every metric of a fixed set of full-car drives (smooth and
rough roads, each mode's kind, a shared bus), which ``test/model/test_full_car_chain.py`` holds the
full car's compiled loop to.

    .venv/bin/python test/make_reference_traces.py
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from suspension_regen.bench_rig import paper_table2, run_bench_point
from suspension_regen.config import default_config_path, resolve
from suspension_regen.simulation import simulate

DURATION_S = 2.0
EVERY = 10
ROUGH = ["road_profile.grade=C", "road_profile.speed_kmh=60"]
RUNS: dict[str, list[str]] = {
    "passive": ["active_controller.mode=passive", *ROUGH],
    "regen_locked": ["active_controller.mode=regen", "linkage_generator.clutch=locked", *ROUGH],
    "regen_one_way": ["active_controller.mode=regen", "linkage_generator.clutch=one_way", *ROUGH],
    "regen_dual": ["active_controller.mode=regen", "linkage_generator.clutch=dual", *ROUGH],
    "semi_skyhook": ["active_controller.mode=semi_skyhook", *ROUGH],
    "semi_groundhook": ["active_controller.mode=semi_groundhook", *ROUGH],
    "active_skyhook": ["active_controller.mode=active_skyhook", *ROUGH],
    "active_lqr": ["active_controller.mode=active_lqr", *ROUGH],
    "energy_aware": ["active_controller.mode=energy_aware", *ROUGH],
    "variable_road": [
        "road_profile.profile=variable",
        "road_profile.segment_lengths_m=[10.0, 10.0, 10.0]",
    ],
    "mean_value_bridge": [
        "active_controller.mode=regen",
        "linkage_generator.electrical_model=mean_value",
        *ROUGH,
    ],
    "compliant_linkage": [
        "active_controller.mode=regen",
        "linkage_generator.clutch=one_way",
        "linkage_generator.torsion_model=thin_walled_cylinder",
        *ROUGH,
    ],
}
OUT = Path(__file__).parent / "data" / "reference_traces.npz"
FULL_CAR_OUT = Path(__file__).parent / "data" / "full_car_reference.json"
FULL_CAR_RUNS: dict[str, tuple[str, list[str]]] = {
    "grade_b_40_default": ("per_corner", ["road_profile.grade=B", "road_profile.speed_kmh=40"]),
    "grade_c_60_default": ("per_corner", ROUGH),
    "grade_d_60_regen": (
        "per_corner",
        ["road_profile.grade=D", "road_profile.speed_kmh=60", "active_controller.mode=regen"],
    ),
    "grade_c_40_passive": (
        "per_corner",
        ["road_profile.grade=C", "road_profile.speed_kmh=40", "active_controller.mode=passive"],
    ),
    "grade_c_60_shared": ("shared", ROUGH),
}
"""Full-car drives of 3 s: each the shipped full car (``storage_bus`` as named), overridden."""
FULL_CAR_DURATION_S = 3.0


def traces() -> dict[str, np.ndarray]:
    arrays: dict[str, np.ndarray] = {}
    for name, overrides in RUNS.items():
        trace = simulate(resolve(None, overrides, DURATION_S)).trace
        for column, values in trace.items():
            arrays[f"{name}/{column}"] = values[::EVERY]
    prototype = resolve(default_config_path("prototype.yaml"))
    for row in paper_table2():
        point = run_bench_point(prototype, row["excitation_hz"])
        arrays[f"bench/{row['excitation_hz']:g}_hz"] = np.array(
            [point.max_current_a, point.max_voltage_v, point.mean_power_w, point.mechanical_power_w]
        )
    return arrays


def full_car_metrics(directory: Path) -> dict[str, dict[str, Any]]:
    """Every metric of each of ``FULL_CAR_RUNS`` (its shared-bus car's file written in
    ``directory``)."""
    import yaml

    from suspension_regen.vehicle import load_vehicle, simulate_vehicle

    shipped = default_config_path("full_car.yaml")
    document = yaml.safe_load(shipped.read_text())
    document["vehicle"]["corner_config"] = str(default_config_path("default.yaml"))
    document["vehicle"]["storage_bus"] = "shared"
    shared = directory / "full_car_shared_bus.yaml"
    shared.write_text(yaml.safe_dump(document))
    files = {"per_corner": shipped, "shared": shared}
    return {
        name: simulate_vehicle(load_vehicle(files[bus], overrides, FULL_CAR_DURATION_S)).metrics
        for name, (bus, overrides) in FULL_CAR_RUNS.items()
    }


if __name__ == "__main__":
    import json
    import tempfile

    arrays: dict[str, Any] = traces()  # savez's keyword arrays are typed as its options
    np.savez_compressed(OUT, **arrays)
    print(f"wrote {OUT} ({OUT.stat().st_size / 1e3:.0f} kB)")
    with tempfile.TemporaryDirectory() as directory:
        metrics = full_car_metrics(Path(directory))
    FULL_CAR_OUT.write_text(json.dumps(metrics, indent=1, sort_keys=True) + "\n")
    print(f"wrote {FULL_CAR_OUT}")
