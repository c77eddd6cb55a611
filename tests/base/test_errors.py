"""halfcar.base.errors: a SimulationError is a RuntimeError that keeps its
message, the kernel's status code and the time it stopped at."""

import pytest

from halfcar.base.errors import SimulationError


def test_simulation_error_keeps_message_status_and_time():
    err = SimulationError("the integrator stopped: too many events", 3, 1.25)
    assert isinstance(err, RuntimeError)
    assert str(err) == "the integrator stopped: too many events"
    assert err.args == ("the integrator stopped: too many events",)
    assert err.status == 3 and err.time == 1.25
    with pytest.raises(RuntimeError, match="too many events"):
        raise err
