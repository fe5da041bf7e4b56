"""Write ``test/data/reference_traces.npz``: the traces of a fixed set of runs (every column, every
tenth step of 2 s at 1 kHz) and the bench rig's Table 2 points, as the implementation that writes
it computes them. ``test_reference_traces.py`` compares the current implementation with them, so
a rewrite of a block (issue 12's compiled kernels) is checked column by column.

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


if __name__ == "__main__":
    arrays: dict[str, Any] = traces()  # savez's keyword arrays are typed as its options
    np.savez_compressed(OUT, **arrays)
    print(f"wrote {OUT} ({OUT.stat().st_size / 1e3:.0f} kB)")
