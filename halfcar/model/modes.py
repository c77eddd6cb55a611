"""Normal modes of the pitch-plane car, with or without wheels.

The undamped modes solve ``K u = w^2 M u`` for the car's linear elements
(springs; tyres in contact; bump stops free): the natural frequencies and
mode shapes, and for each the node of the body (where the body's part of
the shape crosses zero along the wheelbase). The damping ratio of each mode
is that of the linearised car, its dampers at their extension (low-speed
extension) coefficient and its tyres with their damping: the eigenvalue
``lambda`` of the damped system that belongs to the mode gives
``zeta = -Re(lambda) / |lambda|``.

With wheels there are four modes: two of the body (bounce-like and
pitch-like, on the springs and tyres in series) and a wheel hop per axle.
"""

import math
from typing import NamedTuple

import numpy as np

#: Relative tolerance under which a mode counts as pure (a node at infinity,
#: or exactly at the centre of gravity).
PURE_TOL = 1e-9


class Mode(NamedTuple):
    """A normal mode of the car.

    Attributes
    ----------
    frequency : float
        Undamped natural frequency (Hz).
    shape : ndarray, shape (2,) or (4,)
        ``[x1, x2]`` (with wheels ``[x1, x2, u1, u2]``) amplitudes, the
        largest 1.
    node : float
        Oscillation centre of the body, as distance behind the front axle
        (m); ``inf`` for pure bounce, exactly ``a1`` for pure pitch about the
        centre of gravity.
    kind : str
        ``"bounce"`` (node outside the wheelbase), ``"pitch"`` (between the
        axles), ``"corner"`` (at an axle: DI = 1, one corner moves),
        ``"front wheel hop"`` or ``"rear wheel hop"``.
    damping_ratio : float
        Of the linearised car (module docstring), -.
    """

    frequency: float
    shape: np.ndarray
    node: float
    kind: str
    damping_ratio: float = math.nan

    def node_text(self, vehicle):
        """The node in words, for the car the mode belongs to."""
        if math.isinf(self.node):
            return "at infinity (pure bounce)"
        if self.node == vehicle.a1:
            return "at the centre of gravity (pure pitch)"
        if self.node == 0.0:
            return "at the front axle" + (" (the rear corner alone)"
                                          if self.kind == "corner" else "")
        if self.node == vehicle.wheelbase:
            return "at the rear axle" + (" (the front corner alone)"
                                         if self.kind == "corner" else "")
        return f"{self.node:.4g} m behind the front axle"


def _matrices(vehicle):
    """``M, K, C`` (SI) of the linearised car in ``[x1, x2(, u1, u2)]``."""
    wheels = vehicle.front.wheel is not None
    n = 4 if wheels else 2
    M = np.zeros((n, n))
    M[:2, :2] = vehicle.mass_matrix
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    for i, s in enumerate((vehicle.front, vehicle.rear)):
        c = s.damper.extension
        if wheels:
            j = 2 + i
            M[j, j] = s.wheel.mass
            for mat, v in ((K, s.stiffness), (C, c)):
                mat[i, i] += v
                mat[i, j] -= v
                mat[j, i] -= v
                mat[j, j] += v
            K[j, j] += s.wheel.tyre_stiffness
            C[j, j] += s.wheel.tyre_damping
        else:
            K[i, i] += s.stiffness
            C[i, i] += c
    return M, K, C


def _node(x1, x2, vehicle):
    l = vehicle.wheelbase
    if abs(x1 - x2) <= PURE_TOL * max(abs(x1), abs(x2)):
        return math.inf
    node = l * x1 / (x1 - x2) + 0.0
    # Pure modes, exactly: about the centre of gravity, or one corner alone.
    for exact in (vehicle.a1, 0.0, l):
        if abs(node - exact) <= PURE_TOL * l:
            return exact
    return node


def _damping_ratios(M, K, C, shapes):
    """Per undamped mode (columns of ``shapes``), the damping ratio of the
    damped eigenvalue whose mode shape is most like it (mass-weighted)."""
    n = M.shape[0]
    minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ K, -minv @ C]])
    values, vectors = np.linalg.eig(A)
    positions = vectors[:n]
    used = set()
    out = []
    for i in range(shapes.shape[1]):
        u = shapes[:, i]
        best, best_j = -1.0, -1
        for j in range(2 * n):
            if j in used or values[j].imag < 0.0:
                continue
            p = positions[:, j]
            mac = abs(u @ M @ p) ** 2 / ((u @ M @ u) * abs(np.conj(p) @ M @ p))
            if mac > best:
                best, best_j = mac, j
        lam = values[best_j]
        used.add(best_j)
        if lam.imag == 0.0:
            # Overdamped: the mode's two real roots; the other is the next
            # best real root.
            others = [j for j in range(2 * n) if j not in used and values[j].imag == 0.0]
            if others:
                p_scores = [abs(u @ M @ positions[:, j]) ** 2 for j in others]
                k = others[int(np.argmax(p_scores))]
                used.add(k)
                a, b = lam.real, values[k].real
                out.append(-(a + b) / (2.0 * math.sqrt(a * b)))
                continue
        out.append(-lam.real / abs(lam))
    return out


def modes(vehicle):
    """The normal modes of ``vehicle``, slowest first (tuple of :class:`Mode`)."""
    import scipy.linalg

    M, K, C = _matrices(vehicle)
    values, vectors = scipy.linalg.eigh(K, M)
    zetas = _damping_ratios(M, K, C, vectors)
    l = vehicle.wheelbase
    out = []
    for i in range(values.size):
        shape = vectors[:, i] / vectors[np.argmax(np.abs(vectors[:, i])), i]
        x1, x2 = shape[0], shape[1]
        node = _node(x1, x2, vehicle)
        body = vectors[:2, i] @ M[:2, :2] @ vectors[:2, i]
        if values.size == 4 and body < 0.5:
            kind = "front wheel hop" if abs(shape[2]) > abs(shape[3]) else "rear wheel hop"
        elif node == 0.0 or node == l:
            kind = "corner"  # node at an axle: the other corner alone moves
        elif math.isfinite(node) and 0.0 < node < l:
            kind = "pitch"
        else:
            kind = "bounce"
        out.append(Mode(math.sqrt(values[i]) / (2.0 * math.pi), shape, node, kind, zetas[i]))
    return tuple(out)
