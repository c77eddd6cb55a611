"""The kernels' data, named: the car's tables, a run's start and road, the
regime cache.

Named tuples of arrays: numba passes them at the cost of their members
(unboxed once at the Python boundary, a reference count inside), and a
field is read by name at no cost, so a kernel takes three of them instead
of forty positional arrays. Shapes and units: :func:`halfcar.core.integrator.integrate`.

The kernel rules: :mod:`halfcar.core`.
"""

from collections import namedtuple

#: An assembled car (:mod:`halfcar.simulation.assembly`): mass, elements,
#: observers and the static road offset ``E``.
CarTables = namedtuple("CarTables", [
    "minv", "elem_a", "elem_b", "n_branch", "br_k", "br_c", "br_f0", "br_imp",
    "br_has_guard", "br_guard_row", "obs_row", "obs_value_row", "offset",
    "nominal_branch"])

#: One run's start (at rest at ``t = 0-``) and its road schedule in time
#: order (:func:`halfcar.model.road.schedule`).
RunTables = namedtuple("RunTables", [
    "q0", "qd0", "road_y0", "road_slope0", "sch_t", "sch_axle", "sch_height",
    "sch_jump", "sch_slope"])

#: The regime cache's arrays (:func:`halfcar.core.regime.cache_views`).
RegimeCache = namedtuple("RegimeCache", [
    "slot_of", "slot_regime", "next_slot", "slot_z", "slot_phi_dt", "slot_phi_br",
    "slot_mb", "slot_hmax", "slot_order", "slot_ng", "slot_gelem", "slot_gtarget",
    "slot_grow", "slot_gdrow", "slot_gdabs", "slot_gser", "slot_vser", "slot_steps",
    "slot_gram", "slot_cols"])

#: ``slot_of[regime]`` of a regime not cached; ``slot_regime[slot]`` of a
#: free slot.
NO_SLOT = -1
NO_REGIME = -1

#: Entries of ``counts``: events, extrema, output points written.
N_EVENTS, N_EXTREMA, N_WRITTEN = 0, 1, 2
