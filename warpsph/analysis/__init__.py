"""Analysis of impact runs: crater, ejecta, dust, pi-group scaling.

Solver independent (numpy only): every function takes a particle set, a dict of numpy arrays
``x`` (n, 3), ``v`` (n, 3), ``m`` (n,), ``body`` (n,) (and optionally ``x0`` (n, 3), the
initial positions), and a geometry string "plane", "axisymmetric" or "3d".  SI units.
See the module docstrings of ``crater``, ``ejecta``, ``scaling`` and ``report`` for the rules.
"""
from .crater import (crater_profile, crater_metrics, crater_metrics_from_profile, crater_time,
                     growth_stopped, growth_stop_time, growth_window, horizontal_vertical, fraction_profile,
                     crater_metrics_fraction)
from .ejecta import (EARTH_RADIUS, EJECTA_COLUMNS, plane_to_ring_mass, physical_masses,
                     target_mask, excavated_mass, thesis_excavated_mass, ballistic_apex,
                     ejecta_table, write_ejecta_csv, read_ejecta_csv, layer_thickness, dust_budget)
from .scaling import (impactor_mass, pi2, pi_scaling, collins_transient_diameter,
                      collins_final_diameter, ejecta_mass_faster_than)
from .report import (THESIS, atomic_write_text, write_crater_profile_csv, impact_report,
                     write_report, report_markdown)

__all__ = [
    "crater_profile", "crater_metrics", "crater_metrics_from_profile", "crater_time",
    "growth_stopped", "growth_stop_time", "growth_window", "horizontal_vertical", "fraction_profile",
    "crater_metrics_fraction",
    "EARTH_RADIUS", "EJECTA_COLUMNS", "plane_to_ring_mass", "physical_masses", "target_mask",
    "excavated_mass", "thesis_excavated_mass", "ballistic_apex", "ejecta_table",
    "write_ejecta_csv", "read_ejecta_csv", "layer_thickness", "dust_budget",
    "impactor_mass", "pi2", "pi_scaling", "collins_transient_diameter", "collins_final_diameter",
    "ejecta_mass_faster_than",
    "THESIS", "atomic_write_text", "write_crater_profile_csv", "impact_report", "write_report",
    "report_markdown",
]
