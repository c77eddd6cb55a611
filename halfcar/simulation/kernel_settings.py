"""The integrator's fixed settings, shared by single runs and sweeps.

The kernels take every setting as an argument (no defaults in
:mod:`halfcar.core`); these are the values halfcar passes.
"""

#: Longest bracket (guards tested only at its ends), as a fraction of the
#: regime's shortest period: short enough that a guard cannot go out and
#: back between two tests unseen.
BRACKET_FRACTION = 1.0 / 16.0
#: Most switching events before one interval completes without a switch.
MAX_CLUSTER = 64
#: Most regimes a regime cache holds at once.
MAX_SLOTS = 32
