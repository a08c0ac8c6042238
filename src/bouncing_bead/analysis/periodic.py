"""Period-k orbits of the general model: any plate series, a constant or a viscoelastic eps.

Units are the kernel's (``sim/records.py``): lengths in units of the fundamental's amplitude A,
times in units of 1/omega, so that gravity is 1/Gamma with Gamma = A omega^2 / g the
fundamental's peak acceleration (what the paper's inductive sensor measures).

Plate (``PlateMotion``)
    z(theta) = cos theta + sum_k a_k cos(k theta + phi_k)                        (P1)
    with theta the drive phase t + phi of the kernel. The k-th harmonic's share of the
    acceleration is k^2 a_k; the series' true peak acceleration is Gamma max|z''|.

Impact law (``ConstantRestitution``, ``ViscoelasticRestitution``)
    v_n = v_p + eps(u) u,  u = v_p - v  (the normal impact speed relative to the plate)   (Eq. 2)
    The viscoelastic law is stated in the speed w = Gamma u = u_phys omega / g (units of g/omega):
    eps(w) = 1 - b w^{1/5} + (3/5) b^2 w^{2/5}                                    (V1)
    see ``ViscoelasticRestitution`` for its physical form and where the 3/5 comes from.

Return map
    The state just after an impact is (theta, p), p = Gamma v the take-off velocity in units
    of g/omega (with it a period-k orbit has p = pi k whatever the plate and the law, so the
    three coordinates (theta, p, Gamma) of a continuation are of the same size). The flight
    h(t) = z(theta) + v t - t^2 / (2 Gamma)  (Eq. 1) ends at the first T > 0 with
    h(T) = z(theta + T); the map is (theta, p) -> (theta + T, Gamma v_n). Its Jacobian comes
    from implicit differentiation of the flight equation (``return_map``).

A period-k orbit (one impact every k periods) is a fixed point with T = 2 pi k:
G(theta, p, Gamma) = (T - 2 pi k, p_n - p) = 0. Newton's method at fixed Gamma finds it
(``find_orbit``); its eigenvalues give its stability. Pseudo-arclength continuation in
(theta, p, Gamma) follows the whole branch (``continue_branch``): it goes round the folds
(det(J - I) = 0, where Newton at fixed Gamma is singular) and each fold, period doubling
(det(J + I) = 0) and Neimark-Sacker point (det J = 1 with complex eigenvalues) is located by a
bracketed root search in the arclength between two continuation points. ``orbit_bounds``
reads the existence bound (the lowest fold) and the stability bound (where the stable piece
that starts at that fold loses its stability) off the branch. Every orbit on that piece is
checked for grazing by ``first_contact``, a search that cannot miss a contact.

For the sinusoid with constant eps the bounds are the closed forms of ``sim.orbits``:
Gamma_k = k pi (1 - eps)/(1 + eps) and sqrt(Gamma_k^2 + [2 (1 + eps^2)/(1 + eps)^2]^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

TWO_PI = 2.0 * math.pi

FLIGHT_TOL = 1e-14
"""Relative tolerance of the Newton iteration on the flight time."""
ORBIT_TOL = 1e-12
"""Tolerance on the residual |G| of a period-k orbit (radians and units of g/omega)."""
MAX_NEWTON = 60
"""Bound on Newton iterations (flight time, orbit, continuation corrector)."""
MAX_CONTINUATION_STEPS = 20_000
"""Bound on the steps of one continuation."""
MAX_CONTACT_STEPS = 1_000_000
"""Bound on the steps of one safe contact search."""
GRAZE_TOL = 1e-9
"""A first contact earlier than (1 - GRAZE_TOL) T is a graze (the bead meets the plate between
two impacts of the orbit)."""


class PeriodicOrbitError(RuntimeError):
    """A Newton iteration, continuation or contact search that did not converge in its bound."""


# ----------------------------------------------------------------------------------------
# the return map
# ----------------------------------------------------------------------------------------
def flight_time(plate, theta, v, gamma, t_guess):
    """The root T near t_guess of z(theta) + v T - T^2/(2 Gamma) - z(theta + T) (Eq. 1), by
    Newton's method (use ``first_contact`` for the first root)."""
    z0 = float(plate.z(theta))
    t = float(t_guess)
    for _ in range(MAX_NEWTON):
        f = z0 + v * t - t * t / (2.0 * gamma) - float(plate.z(theta + t))
        df = v - t / gamma - float(plate.dz(theta + t))
        if df == 0.0:
            break
        step = f / df
        t -= step
        if abs(step) <= FLIGHT_TOL * max(1.0, abs(t)):
            return t
    raise PeriodicOrbitError(f"flight time: Newton did not converge from {t_guess!r} in "
                             f"{MAX_NEWTON} iterations (theta={theta!r}, v={v!r}, "
                             f"Gamma={gamma!r})")


def return_map(plate, law, theta, p, gamma, t_guess):
    """One flight and impact: (theta, p) -> (theta + T, p_n), with p = Gamma v.

    Returns (T, p_n, J, dG, w, eps): the flight time, the new take-off p, the Jacobian
    J = d(theta_n, p_n)/d(theta, p), the derivative dG = d(theta_n, p_n)/d Gamma at fixed
    (theta, p), the impact speed w = Gamma u (units of g/omega) and eps(w).

    With f(T) = z(theta) + v T - T^2/(2 Gamma) - z(theta + T): f_T = v_in - v_p = -u,
    f_theta = z'(theta) - z'(theta + T), f_v = T, f_Gamma = T^2/(2 Gamma^2), and
    dT = -(f_theta dtheta + f_v dv + f_Gamma dGamma) / f_T; then v_p = z'(theta + T),
    v_in = v - T/Gamma, u = v_p - v_in, v_n = v_p + eps(Gamma u) u (Eq. 2).
    """
    v = p / gamma
    T = flight_time(plate, theta, v, gamma, t_guess)
    th1 = theta + T
    vp = float(plate.dz(th1))
    app = float(plate.d2z(th1))
    vin = v - T / gamma
    u = vp - vin
    if not u > 0:
        raise PeriodicOrbitError(f"no impact: relative speed {u!r} <= 0 at theta={th1!r}")
    w = gamma * u
    e, de = law(w), law.derivative(w)
    v1 = vp + e * u
    fT = -u
    f_th = float(plate.dz(theta)) - vp
    # derivatives with respect to (theta, p, Gamma); v = p / Gamma
    dv = np.array([0.0, 1.0 / gamma, -p / gamma**2])
    dT = -(np.array([f_th, 0.0, T * T / (2.0 * gamma**2)]) + T * dv) / fT
    dth1 = np.array([1.0, 0.0, 0.0]) + dT
    dvp = app * dth1
    dvin = dv - dT / gamma + np.array([0.0, 0.0, T / gamma**2])
    du = dvp - dvin
    dw = gamma * du + np.array([0.0, 0.0, u])
    dv1 = dvp + de * dw * u + e * du
    dp1 = gamma * dv1 + np.array([0.0, 0.0, v1])
    J = np.array([[dth1[0], dth1[1]], [dp1[0], dp1[1]]])
    dG = np.array([dth1[2], dp1[2]])
    return T, gamma * v1, J, dG, w, e


def _residual(plate, law, k, y):
    """G(theta, p, Gamma) = (T - 2 pi k, p_n - p) and its 2x3 derivative, with J and w, eps."""
    theta, p, gamma = float(y[0]), float(y[1]), float(y[2])  # Python floats: faster, same bits
    T, p1, J, dG, w, e = return_map(plate, law, theta, p, gamma, TWO_PI * k)
    G = np.array([T - TWO_PI * k, p1 - p])
    DG = np.column_stack([J - np.eye(2), dG])
    return G, DG, J, w, e


# ----------------------------------------------------------------------------------------
# orbits
# ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Orbit:
    """A period-k orbit: the impact phase ``theta`` (reduced to [0, 2 pi)), the take-off
    velocity ``v`` (units of A omega) and ``p`` = Gamma v (units of g/omega), the impact speed
    ``w`` (g/omega) and the ``eps`` it gets, the Jacobian of the return map, its eigenvalues and
    whether both lie inside the unit circle."""

    k: int
    gamma: float
    theta: float
    p: float
    w: float
    eps: float
    jacobian: np.ndarray
    eigenvalues: np.ndarray
    residual: float

    @property
    def v(self):
        return self.p / self.gamma

    @property
    def stable(self):
        return bool(np.max(np.abs(self.eigenvalues)) < 1.0)


def _orbit(plate, law, k, y, G, J, w, e):
    return Orbit(k=k, gamma=float(y[2]), theta=float(y[0] % TWO_PI), p=float(y[1]), w=w,
                 eps=e, jacobian=J, eigenvalues=np.linalg.eigvals(J),
                 residual=float(np.max(np.abs(G))))


def find_orbit(plate, law, k, gamma, theta0, p0=None):
    """The period-k orbit at ``gamma`` by Newton's method on G(theta, p) = 0 from
    (theta0, p0) (p0 default: pi k); PeriodicOrbitError if it does not converge."""
    _check_k(k)
    y = np.array([float(theta0), math.pi * k if p0 is None else float(p0), float(gamma)])
    for _ in range(MAX_NEWTON):
        G, DG, J, w, e = _residual(plate, law, k, y)
        if np.max(np.abs(G)) <= ORBIT_TOL:
            return _orbit(plate, law, k, y, G, J, w, e)
        y[:2] -= np.linalg.solve(DG[:, :2], G)
    raise PeriodicOrbitError(f"period-{k} orbit at Gamma={gamma!r}: Newton did not converge in "
                             f"{MAX_NEWTON} iterations from theta0={theta0!r}")


def _check_k(k):
    if isinstance(k, bool) or not float(k).is_integer() or k < 1:
        raise ValueError(f"orbit period k={k!r}: must be an integer >= 1")


def orbit_guess(plate, law, k, gamma, side="stable"):
    """A first guess of the period-k orbit at ``gamma``, from the reduction of G = 0 to one
    equation: on the orbit p = pi k, the impact speed is w = Gamma z'(theta) + pi k and Eq. (2)
    gives Gamma z'(theta) (1 + eps(w)) = pi k (1 - eps(w)). Solved on the side of the plate's
    velocity peak where the plate decelerates ('stable') or accelerates ('unstable'), the root
    nearest the end of the upward stroke; None if none."""
    a, peak, b = plate.upstroke()

    def F(th):
        vp = float(plate.dz(th))
        e = law(gamma * vp + math.pi * k)
        return gamma * vp * (1.0 + e) - math.pi * k * (1.0 - e)

    lo_end, hi_end = (peak, b) if side == "stable" else (a, peak)
    th = np.linspace(lo_end, hi_end, 513)
    f = np.array([F(t) for t in th])
    idx = np.flatnonzero(np.sign(f[:-1]) != np.sign(f[1:]))
    if not idx.size:
        return None
    i = idx[-1] if side == "stable" else idx[0]
    return optimize.brentq(F, th[i], th[i + 1], xtol=1e-14)


# ----------------------------------------------------------------------------------------
# grazing: a contact search that cannot miss
# ----------------------------------------------------------------------------------------
def first_contact(plate, theta, v, gamma, t_max):
    """The first t in (0, t_max] at which the bead, leaving the plate at phase theta with
    velocity v, meets it again (None if it does not by t_max).

    The gap g(t) = z(theta) + v t - t^2/(2 Gamma) - z(theta + t) has |g''| <= C = 1/Gamma +
    1 + sum k^2 a_k, so g(t + s) >= g(t) + g'(t) s - C s^2 / 2: stepping to the positive root
    of that bound never steps over a contact (the kernel's no-miss search). Steps shrink
    quadratically onto a transversal contact."""
    if not v > float(plate.dz(theta)):
        raise ValueError(f"first_contact: the bead must leave the plate upward (v={v!r} must "
                         f"exceed the plate velocity {float(plate.dz(theta))!r})")
    C = 1.0 / gamma + plate.accel_bound
    z0 = float(plate.z(theta))
    scale = 1e-13 * (1.0 + abs(v) * t_max)
    t = 0.0
    for _ in range(MAX_CONTACT_STEPS):
        g = z0 + v * t - t * t / (2.0 * gamma) - float(plate.z(theta + t))
        dg = v - t / gamma - float(plate.dz(theta + t))
        if t > 0 and g <= scale:
            return t
        g = max(g, 0.0)
        step = (dg + math.sqrt(dg * dg + 2.0 * C * g)) / C
        if step <= 0.0:  # at rest on the plate with the gap closing: a contact
            return t
        t += step
        if t > t_max:
            return None
    raise PeriodicOrbitError(f"contact search: no result in {MAX_CONTACT_STEPS} steps "
                             f"(theta={theta!r}, v={v!r}, Gamma={gamma!r})")


def grazes(plate, orbit):
    """True if the bead meets the plate before the orbit's next impact at 2 pi k."""
    T = TWO_PI * orbit.k
    tc = first_contact(plate, orbit.theta, orbit.v, orbit.gamma, T * (1.0 + 1e-6))
    return tc is None or tc < T * (1.0 - GRAZE_TOL)


# ----------------------------------------------------------------------------------------
# continuation
# ----------------------------------------------------------------------------------------
@dataclass
class Branch:
    """The branch of period-k orbits traced by ``continue_branch``: the continuation points
    (theta, p, Gamma) in order of arclength with their orbits, and the special points where
    an eigenvalue crosses the unit circle: (i, s, Gamma, kind, orbit), the point lying at
    arclength s past continuation point i (before i + 1); kind 'fold' (eigenvalue +1),
    'period_doubling' (-1) or 'neimark_sacker' (a complex pair)."""

    k: int
    points: list
    orbits: list
    special: list


def _tangent(DG, previous=None):
    t = np.cross(DG[0], DG[1])
    t /= np.linalg.norm(t)
    if previous is not None and t @ previous < 0:
        t = -t
    return t


def _correct(plate, law, k, y0, t0, s, y_start=None):
    """Solve G(y) = 0, t0 . (y - y0) = s by Newton from y0 + s t0 (or y_start)."""
    y = (y0 + s * t0) if y_start is None else y_start.copy()
    for it in range(MAX_NEWTON):
        G, DG, J, w, e = _residual(plate, law, k, y)
        H = np.append(G, t0 @ (y - y0) - s)
        if np.max(np.abs(H)) <= ORBIT_TOL:
            return y, G, DG, J, w, e, it
        y = y - np.linalg.solve(np.vstack([DG, t0]), H)
        if not (y[2] > 0):
            break
    raise PeriodicOrbitError(f"continuation corrector: no convergence at arclength step {s!r} "
                             f"from {y0!r}")


def _indicators(J):
    tr, det = np.trace(J), np.linalg.det(J)
    return {"fold": 1.0 - tr + det, "period_doubling": 1.0 + tr + det,
            "neimark_sacker": det - 1.0}


def continue_branch(plate, law, k, gamma_max, ds=0.05, ds_min=1e-7, ds_max=0.2):
    """Trace the branch of period-k orbits by pseudo-arclength continuation in
    (theta, p, Gamma): from the orbit at ``gamma_max`` on the decelerating side of the plate's
    upward stroke, down through its folds and up again until Gamma exceeds ``gamma_max`` on the
    accelerating side. Each fold, period doubling and Neimark-Sacker point is found by a
    bracketed root (Brent) of its indicator (det(J - I), det(J + I), det J - 1) in the
    arclength between the two continuation points that bracket it.

    Raises ValueError when no period-k orbit exists at ``gamma_max``, PeriodicOrbitError when
    a step fails at ``ds_min`` or the continuation passes MAX_CONTINUATION_STEPS steps."""
    _check_k(k)
    theta0 = orbit_guess(plate, law, k, gamma_max, "stable")
    if theta0 is None:
        raise ValueError(f"no period-{k} orbit at gamma_max={gamma_max!r}: raise gamma_max")
    orb = find_orbit(plate, law, k, gamma_max, theta0)
    y = np.array([theta0 + (orb.theta - theta0 + math.pi) % TWO_PI - math.pi, orb.p, orb.gamma])
    G, DG, J, w, e = _residual(plate, law, k, y)
    t = _tangent(DG)
    if t[2] > 0:
        t = -t
    points, orbits, special = [y], [_orbit(plate, law, k, y, G, J, w, e)], []
    ind = _indicators(J)
    turned = False
    for _ in range(MAX_CONTINUATION_STEPS):
        step = ds
        while True:
            try:
                y1, G1, DG1, J1, w1, e1, it = _correct(plate, law, k, y, t, step)
                t1 = _tangent(DG1, t)
                if t1 @ t > 0.9:  # the tangent turned little: the step stays on the branch
                    break
            except (PeriodicOrbitError, ValueError, np.linalg.LinAlgError):
                pass
            step /= 2.0
            if step < ds_min:
                raise PeriodicOrbitError(f"period-{k} continuation stalled at {y!r}")
        ind1 = _indicators(J1)
        for kind in ind:
            if np.sign(ind[kind]) != np.sign(ind1[kind]):
                sp = _locate(plate, law, k, y, t, step, kind, ind[kind])
                if sp is not None:
                    special.append((len(points) - 1, *sp))
        special.sort(key=lambda sp: (sp[0], sp[1]))
        y, t, ind = y1, t1, ind1
        points.append(y)
        orbits.append(_orbit(plate, law, k, y, G1, J1, w1, e1))
        turned = turned or t[2] > 0
        if turned and y[2] > gamma_max:
            return Branch(k, points, orbits, special)
        ds = min(ds_max, step * 1.5) if it <= 3 else step
    raise PeriodicOrbitError(f"period-{k} continuation: more than {MAX_CONTINUATION_STEPS} "
                             "steps")


def _locate(plate, law, k, y0, t0, s1, kind, f0):
    """The special point of ``kind`` between arclength 0 and s1 from y0 along t0: a Brent root
    of its indicator; (Gamma, kind, orbit), or None for a det J = 1 crossing with real
    eigenvalues (no bifurcation)."""
    cache = {}

    def f(s):
        y, G, DG, J, w, e, _ = _correct(plate, law, k, y0, t0, s)
        cache[s] = (y, G, J, w, e)
        return _indicators(J)[kind]

    s = optimize.brentq(f, 0.0, s1, xtol=1e-14, rtol=1e-15, maxiter=200)
    if s not in cache:
        f(s)
    y, G, J, w, e = cache[s]
    orbit = _orbit(plate, law, k, y, G, J, w, e)
    if kind == "neimark_sacker" and np.all(np.isreal(orbit.eigenvalues)):
        return None
    return s, float(y[2]), kind, orbit


# ----------------------------------------------------------------------------------------
# the bounds
# ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class OrbitBounds:
    """The existence and stability bounds of the period-k orbit.

    ``existence``: the lowest Gamma at which the orbit exists (the lowest fold of the branch).
    ``stability``: the Gamma at which the stable piece of the branch that starts at that fold
    loses its stability (``stability_end``: 'period_doubling', 'fold', 'neimark_sacker'; inf
    and 'none' if it is still stable at gamma_max). ``grazing``: some orbit of that piece (its
    continuation points and both ends) meets the plate between two impacts.
    ``existence_orbit``, ``stability_orbit``: the orbits there."""

    k: int
    existence: float
    stability: float
    stability_end: str
    grazing: bool
    existence_orbit: Orbit
    stability_orbit: Orbit | None


def orbit_bounds(plate, law, k, gamma_max=4.0, **continuation):
    """The existence and stability bounds of the period-k orbit (``OrbitBounds``), from the
    branch traced by ``continue_branch``."""
    br = continue_branch(plate, law, k, gamma_max, **continuation)
    folds = [j for j, sp in enumerate(br.special) if sp[3] == "fold"]
    if not folds:
        raise PeriodicOrbitError(f"period-{k} branch below gamma_max={gamma_max!r} has no fold")
    pos = min(folds, key=lambda j: br.special[j][2])
    i_f, _, g_f, _, orb_f = br.special[pos]
    # the stable piece starts at the fold on the side where the orbits are stable
    after = br.orbits[i_f + 1].stable
    before = br.orbits[i_f].stable
    if after == before:
        raise PeriodicOrbitError(f"period-{k}: no change of stability at the fold Gamma={g_f!r}")
    if after:
        rest = br.special[pos + 1:]
        piece = br.orbits[i_f + 1:(rest[0][0] + 1) if rest else None]
    else:
        rest = br.special[:pos][::-1]
        piece = br.orbits[(rest[0][0] + 1) if rest else 0:i_f + 1]
    end = rest[0] if rest else None
    ends = [orb_f] + ([end[4]] if end else [])
    graze = any(grazes(plate, o) for o in list(piece) + ends)
    if end is None:
        return OrbitBounds(k, g_f, math.inf, "none", graze, orb_f, None)
    return OrbitBounds(k, g_f, end[2], end[3], graze, orb_f, end[4])
