"""The 3-D glide path: from the aircraft's pose to a final approach aligned with a runway, in the air mass, with
the excess energy burnt in loops over the final's entry circle and in a dogleg (an S-turn).

Geometry. The path is planned in the **air mass** (a frame moving with the steady wind ``W``): at a bank φ and a
true airspeed V the aircraft turns on circles of radius ``R = V² / (g tan φ)`` there, so the shortest path of
bounded turn is a Dubins path (:mod:`guidance.dubins`); over the ground it is that path plus ``W t``, a trochoid in
the turns (McGee & Hedrick 2005). The runway's **key point** K (where the final starts, ``d_key`` before the aim
point along the runway, at energy ``E_key``) moves upwind in the air mass, ``K_a(T) = K − W T``, T the time to get
there; the final's air heading carries the crab that keeps its ground track on the centreline,
``ψ_a = ψ_rwy − asin(W⊥ / V)``. T solves ``T = L_air(T) / V`` (a fixed point, contracting by |W|/V).

Energy. A foot of air path costs ``tan(−γ)`` feet of specific energy ``E = h + V²/2g``: ``tan_s`` straight,
``tan_t`` in the planned turns (the same polar at load factor 1/cos φ: :func:`guidance.approach.polar_gamma_turn`).
The shortest path costs ``E_path(0, 0)``; the energy the aircraft has above the key point, ``E − E_key``, beyond
that is burnt by ``k`` full loops on the last circle of the path (the final's entry circle: a descending spiral
over a point before the final) and by a **dogleg**: the path goes through a waypoint W, the direct path's midpoint
moved ``d`` to its right (two Dubins legs, P → W → K; d = 0 is the direct path itself, so E_path grows from there
continuously with d: an S-turn of any size). ``E_path(k, d) = E − E_key`` is solved for d on the number of loops the
excess pays for (the last plan's while it still works: hysteresis). Where d cannot reach it (a short way left), the
nearest is taken and the longitudinal law's speed band absorbs the rest (status :data:`APPROXIMATE`).

Kernels (:mod:`core.jit`) on one record (:data:`GLIDE`): :func:`plan` / :func:`replan` (from the current pose),
:func:`ground_at` (the ground pose at an air-path length), :func:`progress` (the path length nearest a ground
position), :func:`energy_to_go`, :func:`l1_bank` (Park, Deyst & How's L1 guidance on this path: the bank that
steers the ground velocity onto the point L1 ahead) and :func:`l1_line_bank` (the same on the centreline).
"""

from __future__ import annotations

import math

from core.jit import kernel, record_dtype
from guidance import dubins

TWO_PI = 2.0 * math.pi

#: plan() status: the energy met exactly; met within the speed band only (d at a bound); the shortest path
#: costs more energy than there is (short); more loops than allowed would be needed (long)
OK, APPROXIMATE, SHORT, LONG = 0, 1, 2, 3
STATUS = ("ok", "approximate", "short of energy", "too much energy")

#: the path's record: the plan's constants (set by the law before planning), the wind it was planned in, the plan
GLIDE = record_dtype([
    # constants of the plan (the law sets them)
    ("V_fps", float), ("R_ft", float), ("tan_s", float), ("tan_t", float), ("g_fps2", float),
    ("aim_n_ft", float), ("aim_e_ft", float), ("rwy_psi_rad", float), ("d_key_ft", float), ("E_key_ft", float),
    ("d_max_ft", float), ("k_max", int),
    # the wind the plan is made in (the estimate at planning time)
    ("wn_fps", float), ("we_fps", float),
    # the plan: its start (ground position and air heading at t_plan_s), its two legs (Dubins words and lengths,
    # P → W → K), the waypoint W (air frame), the dogleg d and the loops k (on leg 2's last arc)
    ("n0_ft", float), ("e0_ft", float), ("psi0_rad", float), ("t_plan_s", float),
    ("word1", int), ("t1", float), ("p1", float), ("q1", float),
    ("wn_ft", float), ("we_ft", float), ("wpsi_rad", float),
    ("word2", int), ("t2", float), ("p2", float), ("q2", float), ("k", int), ("d_ft", float),
    ("T_s", float), ("L_air_ft", float), ("E_path_ft", float), ("psi_key_rad", float), ("status", int),
    ("has_plan", bool),
])


@kernel
def final_air_heading(r, V):
    """The air heading of the final whose ground track is the runway's (the crab into the crosswind)."""
    psi = r.rwy_psi_rad
    w_perp = -r.wn_fps * math.sin(psi) + r.we_fps * math.cos(psi)  # wind component to the runway's right
    s = w_perp / V
    s = -0.99 if s < -0.99 else (0.99 if s > 0.99 else s)
    return psi - math.asin(s)


@kernel
def key_ground(r):
    """(n, e) of the key point over the ground."""
    return (r.aim_n_ft - r.d_key_ft * math.cos(r.rwy_psi_rad),
            r.aim_e_ft - r.d_key_ft * math.sin(r.rwy_psi_rad))


@kernel
def _turn_length(R, word, t, p, q):
    """The part of a Dubins path (word, t, p, q) of radius R flown turning (ft)."""
    return R * (t + q + (p if word >= dubins.RLR else 0.0))


@kernel
def path_to_key(r, n0, e0, psi0, k, d):
    """The path from the air pose (n0, e0, ψ0) with k loops and a dogleg d (ft, + right), the key point where the
    air mass will have carried it: (word1, t1, p1, q1, W n, e, ψ, word2, t2, p2, q2, T, L_air, E_path), the fixed
    point T = L_air / V."""
    R, V = r.R_ft, r.V_fps
    psi_k = final_air_heading(r, V)
    kn, ke = key_ground(r)
    T = math.hypot(kn - n0, ke - e0) / V
    w1, t1, p1, q1, w2, t2, p2, q2 = 0, 0.0, 0.0, 0.0, 0, 0.0, 0.0, 0.0
    wn, we, wpsi, L = n0, e0, psi0, 0.0
    # loops added to leg 2's last arc where the shortest paths have no fixed point: near the final's entry circle
    # the shortest path to the key point jumps by a loop where the moving key point crosses the turning circle,
    # so that T below the jump maps above it and T above it maps below (T oscillates between two values a loop's
    # flight apart, and the path left after the iterations ends a loop's drift, 1.2 kft in 10 kt, off the key
    # point); from the upper value the path with a loop more is consistent
    extra = 0
    for it in range(120):
        an, ae = kn - r.wn_fps * T, ke - r.we_fps * T  # the key point in the air mass at T
        w0, t0, p0, q0 = dubins.shortest(n0, e0, psi0, an, ae, psi_k, R)
        L0 = R * (t0 + p0 + q0)
        # the waypoint: the direct path's midpoint, moved d to its right
        mn, me, mpsi, _sg = dubins.pose_at(n0, e0, psi0, R, w0, t0, p0, q0, 0.5 * L0)
        wn, we, wpsi = mn - d * math.sin(mpsi), me + d * math.cos(mpsi), mpsi
        w1, t1, p1, q1 = dubins.shortest(n0, e0, psi0, wn, we, wpsi, R)
        w2, t2, p2, q2 = dubins.shortest(wn, we, wpsi, an, ae, psi_k, R)
        q2 += TWO_PI * extra
        L = R * (t1 + p1 + q1 + t2 + p2 + q2 + TWO_PI * k)
        T_new = L / V
        if abs(T_new - T) < 1e-4:
            break
        if it % 40 == 39 and extra < 2:  # no fixed point: from the upper iterate, one loop more
            extra += 1
            T = max(T, T_new)
        else:
            T = T_new
    turn = _turn_length(R, w1, t1, p1, q1) + _turn_length(R, w2, t2, p2, q2) + R * TWO_PI * k
    E = r.tan_s * (L - turn) + r.tan_t * turn
    return w1, t1, p1, q1, wn, we, wpsi, w2, t2, p2, q2, T, L, E


@kernel
def _store(r, n0, e0, psi0, t_s, k, d, path, status):
    w1, t1, p1, q1, wn, we, wpsi, w2, t2, p2, q2, T, L, E = path
    r.n0_ft, r.e0_ft, r.psi0_rad, r.t_plan_s = n0, e0, psi0, t_s
    r.word1, r.t1, r.p1, r.q1 = w1, t1, p1, q1
    r.wn_ft, r.we_ft, r.wpsi_rad = wn, we, wpsi
    r.word2, r.t2, r.p2, r.q2, r.k, r.d_ft = w2, t2, p2, q2, k, d
    r.T_s, r.L_air_ft, r.E_path_ft, r.status = T, L, E, status
    r.psi_key_rad = final_air_heading(r, r.V_fps)
    r.has_plan = True


@kernel
def plan(rec, t_s, n, e, psi_air, E, wn, we):
    """:func:`replan` of ``rec[0]``: the entry from Python."""
    return replan(rec[0], t_s, n, e, psi_air, E, wn, we)


@kernel
def replan(r, t_s, n, e, psi_air, E, wn, we):
    """Replan the path record ``r`` from the ground position (n, e), air heading ψ_air and specific energy E (ft,
    wheels above the field) at t_s in the wind (wn, we) (ft/s, towards north and east): the stored plan and its
    status (module docstring)."""
    r.wn_fps, r.we_fps = wn, we
    avail = E - r.E_key_ft
    direct = path_to_key(r, n, e, psi_air, 0, 0.0)
    E0 = direct[13]
    if avail < E0:
        _store(r, n, e, psi_air, t_s, 0, 0.0, direct, SHORT)
        return SHORT
    # the loops the excess pays for, then the dogleg for the rest; the last plan's count first while it works
    loop_cost = TWO_PI * r.R_ft * r.tan_t
    k_est = int(math.floor((avail - E0) / loop_cost))
    k_est = 0 if k_est < 0 else (r.k_max if k_est > r.k_max else k_est)
    d_max = min(r.d_max_ft, 0.5 * direct[12] + 2.0 * r.R_ft)
    best_k, best_d, best_err = 0, 0.0, math.inf
    for attempt in range(4):
        if attempt == 0:
            if not (r.has_plan and abs(r.k - k_est) <= 1):
                continue
            k = r.k
        else:
            k = k_est + (0, -1, 1)[attempt - 1]
            if k < 0 or k > r.k_max or (r.has_plan and k == r.k and abs(r.k - k_est) <= 1):
                continue
        direct_k = path_to_key(r, n, e, psi_air, k, 0.0)
        lo = direct_k[13] - avail
        if abs(lo) <= 2.0:  # no dogleg needed
            _store(r, n, e, psi_air, t_s, k, 0.0, direct_k, OK)
            return OK
        hi = path_to_key(r, n, e, psi_air, k, d_max)[13] - avail
        if lo <= 0.0 <= hi:  # the dogleg solves it on this k: bisection (E_path is continuous in d)
            a, b, fa = 0.0, d_max, lo
            for _ in range(50):
                m = 0.5 * (a + b)
                fm = path_to_key(r, n, e, psi_air, k, m)[13] - avail
                if (fm > 0.0) == (fa > 0.0):
                    a, fa = m, fm
                else:
                    b = m
                if b - a < 0.5:
                    break
            d = 0.5 * (a + b)
            path = path_to_key(r, n, e, psi_air, k, d)
            err = abs(path[13] - avail)
            if err <= 2.0:  # a root (not a jump of E_path where a Dubins word changes)
                _store(r, n, e, psi_air, t_s, k, d, path, OK)
                return OK
            if err < best_err:
                best_k, best_d, best_err = k, d, err
        if abs(lo) < best_err:  # the nearest this k gets, for the fallback
            best_k, best_d, best_err = k, 0.0, abs(lo)
        if abs(hi) < best_err:
            best_k, best_d, best_err = k, d_max, abs(hi)
    path = path_to_key(r, n, e, psi_air, best_k, best_d)
    status = LONG if (best_k == r.k_max and path[13] < avail) else APPROXIMATE
    _store(r, n, e, psi_air, t_s, best_k, best_d, path, status)
    return status


@kernel
def air_at(r, s):
    """(n, e, ψ, sign) on the air path at air length s from the plan's start (the air mass's frame at the plan's
    start): leg 1 to the waypoint, leg 2 with the loops on its last arc; beyond its end the final goes on."""
    R = r.R_ft
    L1 = R * (r.t1 + r.p1 + r.q1)
    if s <= L1:
        return dubins.pose_at(r.n0_ft, r.e0_ft, r.psi0_rad, R, r.word1, r.t1, r.p1, r.q1, s)
    q2 = r.q2 + TWO_PI * r.k
    L2 = R * (r.t2 + r.p2 + q2)
    if s <= L1 + L2:
        return dubins.pose_at(r.wn_ft, r.we_ft, r.wpsi_rad, R, r.word2, r.t2, r.p2, q2, s - L1)
    n, e, psi, _sign = dubins.pose_at(r.wn_ft, r.we_ft, r.wpsi_rad, R, r.word2, r.t2, r.p2, q2, L2)
    dd = s - L1 - L2
    return n + dd * math.cos(r.psi_key_rad), e + dd * math.sin(r.psi_key_rad), r.psi_key_rad, 0


@kernel
def ground_at(r, s):
    """(n, e, track, sign) over the ground at air length s: the air pose carried by the wind for s / V seconds;
    track the ground velocity's direction there."""
    n, e, psi, sign = air_at(r, s)
    tau = s / r.V_fps
    vn, ve = r.V_fps * math.cos(psi) + r.wn_fps, r.V_fps * math.sin(psi) + r.we_fps
    return n + r.wn_fps * tau, e + r.we_fps * tau, math.atan2(ve, vn), sign


@kernel
def progress(r, n, e, s_guess):
    """The air length s of the point of the ground path nearest (n, e), by Newton's steps from ``s_guess``
    (clamped to [0, L_air + 10 R]: beyond the key point the final goes on)."""
    s = s_guess
    s_max = r.L_air_ft + 10.0 * r.R_ft
    for _ in range(6):
        gn, ge, _trk, _sign = ground_at(r, s)
        _n, _e, psi, _sg = air_at(r, s)
        dn, de = math.cos(psi) + r.wn_fps / r.V_fps, math.sin(psi) + r.we_fps / r.V_fps  # dG/ds
        step = ((n - gn) * dn + (e - ge) * de) / (dn * dn + de * de)
        limit = 0.5 * r.R_ft  # never a jump across a loop
        step = -limit if step < -limit else (limit if step > limit else step)
        s += step
        s = 0.0 if s < 0.0 else (s_max if s > s_max else s)
        if abs(step) < 0.01:
            break
    return s


@kernel
def energy_to_go(r, s):
    """The energy (ft) the plan's path costs from air length s to the key point (0 beyond it)."""
    R = r.R_ft
    if s >= r.L_air_ft:
        return 0.0
    cc1, cc2 = r.word1 >= dubins.RLR, r.word2 >= dubins.RLR
    lengths = (R * r.t1, R * r.p1, R * r.q1, R * r.t2, R * r.p2, R * (r.q2 + TWO_PI * r.k))
    turning = (True, cc1, True, True, cc2, True)
    E = 0.0
    pos = 0.0
    for i in range(6):
        seg = lengths[i]
        rem = pos + seg - max(s, pos)
        if rem > 0.0:
            E += rem * (r.tan_t if turning[i] else r.tan_s)
        pos += seg
    return E


@kernel
def l1_bank(r, n, e, vn, ve, s, L1_ft, g):
    """Park, Deyst & How's L1 guidance (AIAA GNC 2004): the bank (rad, + right) that turns the ground velocity
    (vn, ve) onto the ground path's point L1 ahead of the aircraft (at air length s, its nearest point): lateral
    acceleration a = 2 V_g² sin η / L1, η the angle from the velocity to the line of sight, φ = atan(a / g)."""
    vg = math.hypot(vn, ve)
    if vg < 1.0:
        return 0.0
    # the point on the path whose ground distance from the aircraft is L1 (a few secant steps on the air length)
    ds = L1_ft * r.V_fps / vg
    for _ in range(4):
        pn, pe, _trk, _sg = ground_at(r, s + ds)
        d = math.hypot(pn - n, pe - e)
        if d < 1.0:
            break
        ds *= L1_ft / d
    pn, pe, _trk, _sg = ground_at(r, s + ds)
    ln, le = pn - n, pe - e
    # η: from the velocity to the line of sight, + to the right (clockwise: a compass angle)
    eta = math.atan2(vn * le - ve * ln, vn * ln + ve * le)
    a = 2.0 * vg * vg * math.sin(eta) / L1_ft
    return math.atan(a / g)


def glide_record(*, V_fps: float, bank_deg: float, tan_s: float, tan_t: float, aim_n_ft: float, aim_e_ft: float,
                 rwy_psi_rad: float, d_key_ft: float, E_key_ft: float, d_max_ft: float = 30_000.0, k_max: int = 20,
                 g_fps2: float = 32.174):
    """A path record (:data:`GLIDE`) for these constants: the turn radius is V²/(g tan φ)."""
    from core.jit import record

    R = V_fps * V_fps / (g_fps2 * math.tan(math.radians(bank_deg)))
    return record(GLIDE, V_fps=V_fps, R_ft=R, tan_s=tan_s, tan_t=tan_t, g_fps2=g_fps2, aim_n_ft=aim_n_ft,
                  aim_e_ft=aim_e_ft, rwy_psi_rad=rwy_psi_rad, d_key_ft=d_key_ft, E_key_ft=E_key_ft,
                  d_max_ft=d_max_ft, k_max=k_max)


@kernel
def l1_line_bank(n, e, vn, ve, pn, pe, psi, L1_ft, g):
    """:func:`l1_bank` on the straight line through (pn, pe) at heading ψ (the runway's centreline, flown towards
    ψ): the reference point is where the circle of radius L1 about the aircraft meets the line ahead (the nearest
    point of the line ahead when the aircraft is farther than L1 from it)."""
    vg = math.hypot(vn, ve)
    if vg < 1.0:
        return 0.0
    c, s = math.cos(psi), math.sin(psi)
    along = (n - pn) * c + (e - pe) * s
    cross = -(n - pn) * s + (e - pe) * c
    ahead = math.sqrt(L1_ft * L1_ft - cross * cross) if abs(cross) < L1_ft else 0.0
    qn, qe = pn + (along + ahead) * c, pe + (along + ahead) * s
    ln, le = qn - n, qe - e
    eta = math.atan2(vn * le - ve * ln, vn * ln + ve * le)
    dist = math.hypot(ln, le)
    a = 2.0 * vg * vg * math.sin(eta) / max(dist, L1_ft)
    return math.atan(a / g)
