"""Exceptions raised by halfcar besides ``ValueError`` for bad input."""


class SimulationError(RuntimeError):
    """The integrator stopped: a status code from the kernel, as a message.

    Attributes
    ----------
    status : int
        The kernel's status code (:mod:`halfcar.core.status`).
    time : float
        Simulated time (s) at which it stopped.
    """

    def __init__(self, message, status, time):
        super().__init__(message)
        self.status = status
        self.time = time
