"""Assembly: the one place that turns a model into the kernel's tables.

The kernel (:func:`halfcar.core.integrator.integrate`) knows only a mass
matrix and a list of elements, each acting on a relative coordinate
``d = a . q + b . y`` with a piecewise-affine force law and branch
boundaries that are affine in the augmented state
``z = [q, q', y, y', 1]``. The 2-DOF car is one such assembly; a car with
wheels, tyres or bump stops is another, fed to the same integrator.
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from halfcar.core.tables import CarTables
from halfcar.simulation import elements as parts
from halfcar.simulation.elements import BUMP_STOP, DAMPER, N_ROAD, TYRE, TYRE_AIRBORNE


@dataclass(frozen=True)
class Assembly:
    """Kernel tables of an assembled car (plain arrays), with names.

    Attributes
    ----------
    minv : ndarray, shape (nq, nq)
        Inverse mass matrix.
    elem_a, elem_b : ndarray, shapes (ne, nq), (ne, 2)
        Relative coordinate of each element.
    n_branch : ndarray of int, shape (ne,)
    br_k, br_c, br_f0 : ndarray, shape (ne, B)
    br_imp : ndarray, shape (ne, B, 2)
    br_has_guard : ndarray of bool, shape (ne, B, 2)
    br_guard_row : ndarray, shape (ne, B, 2, N)
    obs_row, obs_value_row : ndarray, shape (no, N)
    offset : ndarray, shape (nq, nr)
        ``E``: static coordinates per unit road height (:func:`road_offset`).
    element_names : tuple of str
        e.g. ``("front", "rear")``.
    branch_names : tuple of tuple of str
        Per element, its branches in order.
    observer_names : tuple of str
        The outputs whose extrema are located.
    element_kinds : tuple of str
        ``"damper"`` (a suspension), ``"bump stop"``, ``"tyre"``.
    nominal_branch : ndarray of int, shape (ne,)
        The branch at static equilibrium (the initial guess).
    """

    minv: np.ndarray
    elem_a: np.ndarray
    elem_b: np.ndarray
    n_branch: np.ndarray
    br_k: np.ndarray
    br_c: np.ndarray
    br_f0: np.ndarray
    br_imp: np.ndarray
    br_has_guard: np.ndarray
    br_guard_row: np.ndarray
    obs_row: np.ndarray
    obs_value_row: np.ndarray
    offset: np.ndarray
    element_names: tuple
    branch_names: tuple
    observer_names: tuple
    element_kinds: tuple
    nominal_branch: np.ndarray

    @property
    def n_coordinates(self):
        """``nq``: 2 (body heave at the axles) or 4 (and the wheels)."""
        return self.minv.shape[0]

    @property
    def n_elements(self):
        return len(self.element_kinds)

    def of_kind(self, kind):
        """Indices of the elements of one kind (ndarray of int, ascending)."""
        return np.array([e for e, k in enumerate(self.element_kinds) if k == kind],
                        dtype=np.int64)

    @cached_property
    def dampers(self):
        """The suspensions' elements (spring and damper), front then rear."""
        return self.of_kind(DAMPER)

    @cached_property
    def tyres(self):
        """The tyres' elements, front then rear (empty without wheels)."""
        return self.of_kind(TYRE)

    @cached_property
    def bump_stops(self):
        """The bump-stop element of each axle, ``(front, rear)``, None where
        that axle has none."""
        stops = self.of_kind(BUMP_STOP)
        return tuple(next((int(e) for e in stops if self.element_names[e] == axle), None)
                     for axle in ("front", "rear"))

    @property
    def has_wheels(self):
        """Whether the wheels are coordinates (the 4-DOF car)."""
        return self.tyres.size > 0

    @cached_property
    def tyre_loads(self):
        """Static load of each tyre (N), shape (n tyres,): the airborne branch
        carries ``-P`` relative to static, so its ``f0`` is ``P``."""
        return self.br_f0[self.tyres, TYRE_AIRBORNE]

    def kernel_tables(self, observers=None):
        """The car as the kernel takes it (:class:`halfcar.core.tables.CarTables`),
        with other observers ``(rate rows, value rows)`` if given
        (:func:`metric_observers`)."""
        obs_row, obs_value_row = (self.obs_row, self.obs_value_row) if observers is None \
            else observers
        return CarTables(self.minv, self.elem_a, self.elem_b, self.n_branch, self.br_k,
                         self.br_c, self.br_f0, self.br_imp, self.br_has_guard,
                         self.br_guard_row, obs_row, obs_value_row, self.offset,
                         self.nominal_branch)

    def equilibrium(self, road_height):
        """Static coordinates ``q = E y`` (m) on road heights ``y`` (m), shape (nq,)."""
        return self.offset @ road_height


def road_offset(elem_a, elem_b, stiffness):
    """``E`` (nq, nr): static coordinates per unit road height.

    Solves ``sum_e k_e a_e (a_e . E + b_e) = 0`` for the element stiffnesses
    ``k`` (N/m, shape (ne,)); the kernel works relative to ``E y``. Where
    the car can follow the road rigidly (every element at zero deflection:
    ``a_e . E + b_e = 0`` for all, as for every car halfcar assembles) that
    ``E`` is whole numbers and is returned exactly: a rounded one would
    leave round-off in the relative coordinates of a corner at rest, which
    the branch settling would have to tell from motion.
    """
    k_mat = (elem_a.T * stiffness) @ elem_a
    offset = np.linalg.solve(k_mat, -(elem_a.T * stiffness) @ elem_b)
    rigid = np.round(offset)
    if np.array_equal(elem_a @ rigid + elem_b, np.zeros_like(elem_b)):
        return rigid + 0.0  # no negative zeros
    return offset


def assemble(vehicle):
    """Assemble ``vehicle`` into the kernel's tables.

    Without wheels: the paper's 2-DOF car, ``q = [x1, x2]`` (body heave at
    the axles), each suspension acting on ``d_i = x_i - y_i``. With wheels
    (both axles): the 4-DOF car, ``q = [x1, x2, u1, u2]``, suspensions on
    ``x_i - u_i`` and push-only tyres on ``u_i - y_i`` carrying the static
    loads ``P_i = g (m_corner,i + mu_i)``. Bump stops act on the suspension
    deflection. The observers are the body heave at each axle.
    """
    from halfcar.model.wheel import STANDARD_GRAVITY

    wheels = (vehicle.front.wheel, vehicle.rear.wheel)
    four = wheels[0] is not None  # a Vehicle has wheels on both axles or neither
    nq = 4 if four else 2
    size = 2 * nq + 2 * N_ROAD + 1
    mass = np.zeros((nq, nq))
    mass[:2, :2] = vehicle.mass_matrix
    elements = []
    for i, (axle, susp) in enumerate((("front", vehicle.front), ("rear", vehicle.rear))):
        a = np.zeros(nq)
        b = np.zeros(N_ROAD)
        a[i] = 1.0
        if four:
            a[2 + i] = -1.0
        else:
            b[i] = -1.0
        elements.append(parts.suspension_element(axle, susp, a, b, size, nq))
        if susp.bump_stop is not None:
            elements.append(parts.bump_stop_element(axle, susp.bump_stop, a, b, size, nq))
    if four:
        corner = (vehicle.front_mass, vehicle.rear_mass)
        for i, (axle, wheel) in enumerate(zip(("front", "rear"), wheels)):
            mass[2 + i, 2 + i] = wheel.mass
            a = np.zeros(nq)
            b = np.zeros(N_ROAD)
            a[2 + i] = 1.0
            b[i] = -1.0
            load = STANDARD_GRAVITY * (corner[i] + wheel.mass)
            elements.append(parts.tyre_element(axle, wheel, load, a, b, size, nq))
    ne = len(elements)
    nb = max(len(el.branches) for el in elements)
    n_branch = np.array([len(el.branches) for el in elements], dtype=np.int64)
    br_k, br_c, br_f0 = (np.zeros((ne, nb)) for _ in range(3))
    br_imp = np.zeros((ne, nb, 2))
    br_has_guard = np.zeros((ne, nb, 2), dtype=np.bool_)
    br_guard_row = np.zeros((ne, nb, 2, size))
    for e, el in enumerate(elements):
        for j, (k, c, f0, down, up, _) in enumerate(el.branches):
            br_k[e, j], br_c[e, j], br_f0[e, j] = k, c, f0
            br_imp[e, j] = (down, up)
            for side, row in enumerate(el.guards[j]):
                if row is not None:
                    br_has_guard[e, j, side] = True
                    br_guard_row[e, j, side] = row
    elem_a = np.array([el.a for el in elements])
    elem_b = np.array([el.b for el in elements])
    nominal = np.array([el.nominal for el in elements], dtype=np.int64)
    obs_row = np.zeros((2, size))
    obs_value_row = np.zeros((2, size))
    for i in range(2):
        obs_row[i, nq + i] = 1.0
        obs_value_row[i, i] = 1.0
    k_nominal = br_k[np.arange(ne), nominal]
    return Assembly(
        minv=np.linalg.inv(mass), elem_a=elem_a, elem_b=elem_b,
        n_branch=n_branch, br_k=br_k, br_c=br_c, br_f0=br_f0, br_imp=br_imp,
        br_has_guard=br_has_guard, br_guard_row=br_guard_row,
        obs_row=obs_row, obs_value_row=obs_value_row,
        offset=road_offset(elem_a, elem_b, k_nominal),
        element_names=tuple(el.axle for el in elements),
        branch_names=tuple(tuple(br[-1] for br in el.branches) for el in elements),
        observer_names=("front", "rear"), element_kinds=tuple(el.kind for el in elements),
        nominal_branch=nominal)


def metric_observers(asm):
    """The observers of a metrics run (:mod:`halfcar.core.metrics`): the
    front and rear body heave (the assembly's own) and their difference
    ``x2 - x1`` (m), as ``(rate rows, value rows)``, shapes (3, N)."""
    rate = np.zeros((3, asm.obs_row.shape[1]))
    value = np.zeros_like(rate)
    rate[:2] = asm.obs_row
    value[:2] = asm.obs_value_row
    rate[2] = asm.obs_row[1] - asm.obs_row[0]
    value[2] = asm.obs_value_row[1] - asm.obs_value_row[0]
    return rate, value

